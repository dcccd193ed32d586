// `beckon topics`, `echo` and `pub`: look at and talk to a live DDS domain, ROS 2 nodes included.
#include <chrono>
#include <csignal>
#include <fstream>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include "beckon/host/runtime.hpp"
#include "beckon/msgs.hpp"
#include "beckon/recording/recording.hpp"
#include "cli.hpp"

namespace beckon::cli {
namespace {

using host::Entity;
using host::QosPtr;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

std::optional<int> domain_of(const Args& args) {
  std::string text = args.value("--domain").value_or("");
  if (text.empty())
    if (const char* env = std::getenv("ROS_DOMAIN_ID")) text = env;
  if (text.empty()) return 0;
  const auto v = parse_number(text, "--domain");
  if (!v || *v < 0 || *v > 232 || *v != static_cast<int>(*v)) {
    std::cerr << "beckon: the DDS domain must be an integer from 0 to 232\n";
    return std::nullopt;
  }
  return static_cast<int>(*v);
}

struct Endpoint {
  std::string topic;
  std::string type;
  bool writer;
  bool reliable;
  bool transient_local;
};

// Endpoints discovered on the domain through the DCPSPublication/DCPSSubscription topics.
std::vector<Endpoint> discover(dds_entity_t participant, double wait_s, const std::string& only_topic = {}) {
  Entity pubs(dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr));
  Entity subs(dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr));
  const auto deadline = Clock::now() + std::chrono::duration<double>(wait_s);
  std::vector<Endpoint> found;
  std::set<std::string> keys;
  while (true) {
    for (const auto& [reader, is_writer] : {std::pair{pubs.get(), true}, std::pair{subs.get(), false}}) {
      void* samples[32] = {};
      dds_sample_info_t infos[32];
      const dds_return_t n = dds_read(reader, samples, infos, 32, 32);
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        std::string key(reinterpret_cast<const char*>(e->key.v), sizeof e->key.v);
        if (!keys.insert(key).second) continue;
        Endpoint ep{e->topic_name, e->type_name, is_writer, true, false};
        if (ep.topic.rfind("DCPS", 0) == 0) continue;
        dds_reliability_kind_t rk;
        dds_duration_t blocking;
        if (dds_qget_reliability(e->qos, &rk, &blocking)) ep.reliable = rk == DDS_RELIABILITY_RELIABLE;
        dds_durability_kind_t dk;
        if (dds_qget_durability(e->qos, &dk)) ep.transient_local = dk != DDS_DURABILITY_VOLATILE;
        found.push_back(ep);
      }
      if (n > 0) dds_return_loan(reader, samples, n);
    }
    if (!only_topic.empty() &&
        std::any_of(found.begin(), found.end(), [&](const Endpoint& e) { return e.topic == only_topic; }))
      break;
    if (Clock::now() >= deadline || g_interrupted) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return found;
}

// The type of a topic: --type, or what the domain says, or a clear error.
const TypeSupport* resolve_type(const Args& args, const std::string& topic, const std::vector<Endpoint>& seen) {
  std::string type_name = args.value("--type").value_or("");
  if (type_name.empty())
    for (const Endpoint& e : seen)
      if (e.topic == topic) type_name = e.type;
  if (type_name.empty()) {
    std::cerr << "beckon: cannot tell the type of topic '" << topic
              << "' (nobody uses it yet); pass --type, one of:\n";
    for (const TypeSupport* t : all_types()) std::cerr << "  " << t->name << "\n";
    return nullptr;
  }
  const TypeSupport* t = find_type(type_name);
  if (!t) std::cerr << "beckon: type '" << type_name << "' has no codec in this beckon (see beckon pub --help)\n";
  return t;
}

// What a reader must ask for to match every writer of the topic: reliable and latched only when
// every writer is (best effort and volatile when nobody writes yet).
std::pair<bool, bool> offered_qos(const std::vector<Endpoint>& seen, const std::string& topic) {
  bool reliable = true, latched = true, any = false;
  for (const Endpoint& e : seen)
    if (e.topic == topic && e.writer) {
      any = true;
      reliable = reliable && e.reliable;
      latched = latched && e.transient_local;
    }
  if (!any) return {false, false};
  return {reliable, latched};
}

Entity make_participant(const Args& args) {
  const auto domain = domain_of(args);
  if (!domain) return Entity();
  Entity p(dds_create_participant(static_cast<dds_domainid_t>(*domain), nullptr, nullptr));
  if (p.get() < 0) {
    std::cerr << "beckon: cannot create a DDS participant: " << dds_strretcode(p.get()) << "\n";
    return Entity();
  }
  return p;
}

}  // namespace

int cmd_topics(const Args& args) {
  if (args.has("--help")) {
    std::cout << "usage: beckon topics [--domain D] [--wait S]\nLists live topics (waits S s, default 1.5, "
                 "for discovery) with their types and writer/reader counts.\n";
    return 0;
  }
  double wait = 1.5;
  if (const auto w = args.value("--wait")) {
    const auto v = parse_number(*w, "--wait");
    if (!v) return 2;
    wait = *v;
  }
  Entity participant = make_participant(args);
  if (participant.get() <= 0) return 2;
  const auto endpoints = discover(participant.get(), wait);
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> topics;
  for (const Endpoint& e : endpoints) {
    auto& counts = topics[{e.topic, e.type}];
    (e.writer ? counts.first : counts.second)++;
  }
  std::cout << std::left << std::setw(32) << "TOPIC" << std::setw(44) << "TYPE" << "WRITERS READERS\n";
  for (const auto& [key, counts] : topics)
    std::cout << std::setw(32) << key.first << std::setw(44) << key.second << std::setw(8) << counts.first
              << counts.second << "\n";
  return 0;
}

int cmd_echo(const Args& args) {
  if (args.has("--help") || args.positional.size() != 1) {
    std::cout << "usage: beckon echo TOPIC [--type T] [--count N] [--timeout S] [--domain D]\n"
                 "Prints each sample as one JSON line. Exit 0 after N samples or on SIGINT,\n"
                 "1 when the timeout passes first, 2 for bad arguments.\n";
    return args.has("--help") ? 0 : 2;
  }
  const std::string topic_name = args.positional[0];
  std::optional<long> count;
  if (const auto c = args.value("--count")) {
    const auto v = parse_number(*c, "--count");
    if (!v || *v < 1) return 2;
    count = static_cast<long>(*v);
  }
  std::optional<double> timeout;
  if (const auto t = args.value("--timeout")) {
    timeout = parse_number(*t, "--timeout");
    if (!timeout) return 2;
  }
  Entity participant = make_participant(args);
  if (participant.get() <= 0) return 2;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto seen = args.has("--type") ? std::vector<Endpoint>{} : discover(participant.get(), timeout.value_or(3.0), topic_name);
  const TypeSupport* type = resolve_type(args, topic_name, seen);
  if (!type) return 2;
  const auto [reliable, latched] = offered_qos(seen, topic_name);
  Entity topic(dds_create_topic(participant.get(), type->descriptor, topic_name.c_str(), nullptr, nullptr));
  if (topic.get() < 0) {
    std::cerr << "beckon echo: cannot create topic '" << topic_name << "': " << dds_strretcode(topic.get()) << "\n";
    return 2;
  }
  QosPtr qos(dds_create_qos());
  dds_qset_reliability(qos.get(), reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
  dds_qset_durability(qos.get(), latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1000);
  Entity reader(dds_create_reader(participant.get(), topic.get(), qos.get(), nullptr));
  Entity waitset(dds_create_waitset(participant.get()));
  Entity cond(dds_create_readcondition(reader.get(), DDS_ANY_STATE));
  dds_waitset_attach(waitset.get(), cond.get(), 0);
  const auto deadline = timeout ? Clock::now() + std::chrono::duration<double>(*timeout) : Clock::time_point::max();
  long printed = 0;
  while (!g_interrupted && (!count || printed < *count)) {
    if (Clock::now() >= deadline) return 1;
    dds_waitset_wait(waitset.get(), nullptr, 0, DDS_MSECS(100));
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader.get(), samples, infos, 16, 16);
    for (dds_return_t i = 0; i < n && (!count || printed < *count); ++i) {
      if (!infos[i].valid_data) continue;
      std::cout << type->to_json(samples[i]).dump() << "\n" << std::flush;
      ++printed;
    }
    if (n > 0) dds_return_loan(reader.get(), samples, n);
  }
  return 0;
}

int cmd_pub(const Args& args) {
  if (args.has("--help") || args.positional.size() != 2) {
    std::cout << "usage: beckon pub TOPIC JSON [--type T] [--rate HZ] [--count N] [--domain D]\n"
                 "Publishes the JSON sample (fields left out are zero or empty) once, or N times at\n"
                 "HZ. Types: beckon::msg::Intent, geometry_msgs::msg::dds_::Twist_, ... (see --type).\n"
                 "NaN and Infinity may be written as the strings \"NaN\", \"Infinity\", \"-Infinity\".\n";
    return args.has("--help") ? 0 : 2;
  }
  const std::string topic_name = args.positional[0];
  double rate = 10.0;
  if (const auto r = args.value("--rate")) {
    const auto v = parse_number(*r, "--rate");
    if (!v || *v <= 0) return 2;
    rate = *v;
  }
  long count = args.has("--rate") ? 0 : 1;  // with a rate and no count: until interrupted
  if (const auto c = args.value("--count")) {
    const auto v = parse_number(*c, "--count");
    if (!v || *v < 1) return 2;
    count = static_cast<long>(*v);
  }
  Entity participant = make_participant(args);
  if (participant.get() <= 0) return 2;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto seen = args.has("--type") ? std::vector<Endpoint>{} : discover(participant.get(), 3.0, topic_name);
  const TypeSupport* type = resolve_type(args, topic_name, seen);
  if (!type) return 2;
  Json json;
  try {
    json = Json::parse(args.positional[1]);
  } catch (const JsonError& e) {
    std::cerr << "beckon pub: the sample is not valid JSON: " << e.what() << "\n";
    return 2;
  }
  std::vector<std::byte> storage(type->descriptor->m_size);
  void* sample = storage.data();
  try {
    type->from_json(json, sample);
  } catch (const JsonError& e) {
    dds_sample_free(sample, type->descriptor, DDS_FREE_CONTENTS);
    std::cerr << "beckon pub: " << e.what() << " (type " << type->name << ")\n";
    return 2;
  }
  Entity topic(dds_create_topic(participant.get(), type->descriptor, topic_name.c_str(), nullptr, nullptr));
  // Reliable and transient-local match every reader, latched ones included.
  QosPtr qos(dds_create_qos());
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 10);
  Entity writer(dds_create_writer(participant.get(), topic.get(), qos.get(), nullptr));
  // Give known readers time to match so the first sample is not lost. With --type nothing was
  // discovered, so there may be readers all the same: wait for one as well.
  const bool expect_reader = args.has("--type") ||
      std::any_of(seen.begin(), seen.end(), [&](const Endpoint& e) { return e.topic == topic_name && !e.writer; });
  const auto match_deadline = Clock::now() + std::chrono::seconds(3);
  dds_publication_matched_status_t st{};
  bool matched = false;
  while (expect_reader && Clock::now() < match_deadline) {
    dds_get_publication_matched_status(writer.get(), &st);
    if ((matched = st.current_count > 0)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  // A reader learns of this writer about when the writer learns of it, and a best-effort reader
  // drops what arrives before: a moment's grace lets the match complete both ways.
  if (matched) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  int rc = 0;
  const auto period = std::chrono::duration<double>(1.0 / rate);
  auto next = Clock::now();
  for (long i = 0; (count == 0 || i < count) && !g_interrupted; ++i) {
    if (dds_write(writer.get(), sample) < 0) {
      std::cerr << "beckon pub: write failed\n";
      rc = 1;
      break;
    }
    next += std::chrono::duration_cast<Clock::duration>(period);
    if (count == 0 || i + 1 < count) std::this_thread::sleep_until(next);
  }
  // Let reliable delivery finish before the writer goes. Best-effort readers never acknowledge,
  // and one matched just now may still wait for a heartbeat to take the sample: a moment more.
  dds_wait_for_acks(writer.get(), DDS_SECS(2));
  if (matched) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  dds_sample_free(sample, type->descriptor, DDS_FREE_CONTENTS);
  return rc;
}

}  // namespace beckon::cli

namespace beckon::cli {

int cmd_record(const Args& args) {
  const std::string output = args.value("--output").value_or("");
  if (args.has("--help") || args.positional.empty() || output.empty()) {
    std::cout << "usage: beckon record TOPIC... -o FILE [--duration S] [--count N] [--wait S] [--domain D]\n"
                 "Writes every sample on the topics to FILE as a beckon recording (JSON lines: a header,\n"
                 "then {\"t\",\"topic\",\"type\",\"data\"} per sample) until S seconds pass, N samples are\n"
                 "written, or SIGINT. Types come from the topics' writers (waits up to --wait S, default 3,\n"
                 "for them). replay.file and skeleton.file play recordings back. Exit 0 done, 2 bad input.\n";
    return args.has("--help") ? 0 : 2;
  }
  std::optional<double> duration, wait = 3.0;
  std::optional<long> count;
  if (const auto d = args.value("--duration")) {
    duration = parse_number(*d, "--duration");
    if (!duration || *duration <= 0) return 2;
  }
  if (const auto w = args.value("--wait")) {
    wait = parse_number(*w, "--wait");
    if (!wait || *wait < 0) return 2;
  }
  if (const auto c = args.value("--count")) {
    const auto v = parse_number(*c, "--count");
    if (!v || *v < 1) return 2;
    count = static_cast<long>(*v);
  }
  Entity participant = make_participant(args);
  if (participant.get() <= 0) return 2;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);

  // Discovery until every topic has a writer (or the wait is over).
  std::vector<Endpoint> seen;
  const auto give_up = Clock::now() + std::chrono::duration<double>(*wait);
  for (;;) {
    seen = discover(participant.get(), 0.2);
    const bool all = std::all_of(args.positional.begin(), args.positional.end(), [&](const std::string& t) {
      return std::any_of(seen.begin(), seen.end(), [&](const Endpoint& e) { return e.topic == t && e.writer; });
    });
    if (all || Clock::now() >= give_up || g_interrupted) break;
  }
  struct Recorded {
    recording::TopicInfo info;
    const TypeSupport* type;
    Entity topic, reader;
  };
  std::vector<Recorded> recorded;
  for (const std::string& name : args.positional) {
    const TypeSupport* type = resolve_type(args, name, seen);
    if (!type) return 2;
    const auto [reliable, latched] = offered_qos(seen, name);
    Recorded r{{name, std::string(type->name), reliable, latched}, type, Entity(), Entity()};
    r.topic = Entity(dds_create_topic(participant.get(), type->descriptor, name.c_str(), nullptr, nullptr));
    if (r.topic.get() < 0) {
      std::cerr << "beckon record: cannot create topic '" << name << "': " << dds_strretcode(r.topic.get()) << "\n";
      return 2;
    }
    QosPtr qos(dds_create_qos());
    dds_qset_reliability(qos.get(), reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(100));
    dds_qset_durability(qos.get(), latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 10000);  // bursts wait for the writer thread
    r.reader = Entity(dds_create_reader(participant.get(), r.topic.get(), qos.get(), nullptr));
    recorded.push_back(std::move(r));
  }
  std::ofstream out(output, std::ios::trunc);
  if (!out) {
    std::cerr << "beckon record: cannot write '" << output << "'\n";
    return 2;
  }
  std::vector<recording::TopicInfo> infos;
  for (const Recorded& r : recorded) infos.push_back(r.info);
  out << recording::header_line(infos) << "\n" << std::flush;

  Entity waitset(dds_create_waitset(participant.get()));
  std::vector<Entity> conditions;
  for (const Recorded& r : recorded) {
    conditions.emplace_back(dds_create_readcondition(r.reader.get(), DDS_ANY_STATE));
    dds_waitset_attach(waitset.get(), conditions.back().get(), 0);
  }
  const auto end = duration ? Clock::now() + std::chrono::duration<double>(*duration) : Clock::time_point::max();
  long written = 0;
  while (!g_interrupted && (!count || written < *count) && Clock::now() < end) {
    dds_waitset_wait(waitset.get(), nullptr, 0, DDS_MSECS(50));
    for (const Recorded& r : recorded) {
      void* samples[32] = {};
      dds_sample_info_t infos_[32];
      const dds_return_t n = dds_take(r.reader.get(), samples, infos_, 32, 32);
      for (dds_return_t i = 0; i < n && (!count || written < *count); ++i) {
        if (!infos_[i].valid_data) continue;
        out << recording::sample_line(infos_[i].source_timestamp, r.info.topic, r.info.type, r.type->to_json(samples[i]))
            << "\n";
        ++written;
      }
      if (n > 0) dds_return_loan(r.reader.get(), samples, n);
    }
    out.flush();
  }
  if (!out) {
    std::cerr << "beckon record: writing '" << output << "' failed\n";
    return 1;
  }
  std::cerr << "beckon record: " << written << " sample(s) to " << output << "\n";
  return 0;
}

}  // namespace beckon::cli
