// `beckon topics`, `echo`, `pub`, `record` and `play`: look at and talk to a live DDS domain,
// ROS 2 nodes included.
#include <chrono>
#include <csignal>
#include <fstream>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "beckon/host/runtime.hpp"
#include "beckon/msgs.hpp"
#include "beckon/recording/recording.hpp"
#include "commands.hpp"

namespace beckon::cli {
namespace {

using host::Entity;
using host::QosPtr;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

// What every bus command takes: the domain, and the type for topics nobody uses yet.
struct BusOptions {
  std::optional<int> domain;  // --domain; default $ROS_DOMAIN_ID, else 0
  std::string type;           // --type; empty: what the domain says
};

void add_bus_options(CLI::App& cmd, BusOptions& o, bool with_type = true) {
  cmd.add_option("--domain", o.domain, "DDS domain (ROS_DOMAIN_ID); default $ROS_DOMAIN_ID or 0")
      ->type_name("D")
      ->check(CLI::Range(0, 232));
  if (with_type)
    cmd.add_option("--type", o.type, "DDS type name, for a topic nobody uses yet (e.g. beckon::msg::Intent)")->type_name("T");
}

std::optional<int> domain_of(const BusOptions& o) {
  if (o.domain) return *o.domain;
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (!env || !*env) return 0;
  try {
    std::size_t used = 0;
    const int v = std::stoi(env, &used);
    if (used == std::string(env).size() && v >= 0 && v <= 232) return v;
  } catch (const std::exception&) {
  }
  std::cerr << "beckon: ROS_DOMAIN_ID must be an integer from 0 to 232, not '" << env << "'\n";
  return std::nullopt;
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
const TypeSupport* resolve_type(const BusOptions& o, const std::string& topic, const std::vector<Endpoint>& seen) {
  std::string type_name = o.type;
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

Entity make_participant(const BusOptions& o) {
  const auto domain = domain_of(o);
  if (!domain) return Entity();
  Entity p(dds_create_participant(static_cast<dds_domainid_t>(*domain), nullptr, nullptr));
  if (p.get() < 0) {
    std::cerr << "beckon: cannot create a DDS participant: " << dds_strretcode(p.get()) << "\n";
    return Entity();
  }
  return p;
}

int topics(const BusOptions& bus, double wait) {
  Entity participant = make_participant(bus);
  if (participant.get() <= 0) return kBadInput;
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
  return kOk;
}

int echo(const BusOptions& bus, const std::string& topic_name, std::optional<long> count, std::optional<double> timeout) {
  Entity participant = make_participant(bus);
  if (participant.get() <= 0) return kBadInput;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto seen = !bus.type.empty() ? std::vector<Endpoint>{} : discover(participant.get(), timeout.value_or(3.0), topic_name);
  const TypeSupport* type = resolve_type(bus, topic_name, seen);
  if (!type) return kBadInput;
  const auto [reliable, latched] = offered_qos(seen, topic_name);
  Entity topic(dds_create_topic(participant.get(), type->descriptor, topic_name.c_str(), nullptr, nullptr));
  if (topic.get() < 0) {
    std::cerr << "beckon echo: cannot create topic '" << topic_name << "': " << dds_strretcode(topic.get()) << "\n";
    return kBadInput;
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
    if (Clock::now() >= deadline) return kFailed;
    dds_waitset_wait(waitset.get(), nullptr, 0, DDS_MSECS(100));
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_take(reader.get(), samples, infos, 16, 16);
    for (dds_return_t i = 0; i < n && (!count || printed < *count); ++i) {
      if (!infos[i].valid_data) continue;
      std::cout << json::dump(type->to_json(samples[i])) << "\n" << std::flush;
      ++printed;
    }
    if (n > 0) dds_return_loan(reader.get(), samples, n);
  }
  return 0;
}

int pub(const BusOptions& bus, const std::string& topic_name, const std::string& json_text, std::optional<double> rate_hz,
        std::optional<long> count_given) {
  const double rate = rate_hz.value_or(10.0);
  const long count = count_given.value_or(rate_hz ? 0 : 1);  // with a rate and no count: until interrupted
  Entity participant = make_participant(bus);
  if (participant.get() <= 0) return kBadInput;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  const auto seen = !bus.type.empty() ? std::vector<Endpoint>{} : discover(participant.get(), 3.0, topic_name);
  const TypeSupport* type = resolve_type(bus, topic_name, seen);
  if (!type) return kBadInput;
  Json json;
  try {
    json = json::parse(json_text);
  } catch (const JsonError& e) {
    std::cerr << "beckon pub: the sample is not valid JSON: " << e.what() << "\n";
    return kBadInput;
  }
  std::vector<std::byte> storage(type->descriptor->m_size);
  void* sample = storage.data();
  try {
    type->from_json(json, sample);
  } catch (const JsonError& e) {
    dds_sample_free(sample, type->descriptor, DDS_FREE_CONTENTS);
    std::cerr << "beckon pub: " << e.what() << " (type " << type->name << ")\n";
    return kBadInput;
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
  const bool expect_reader = !bus.type.empty() ||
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
      rc = kFailed;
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

struct RecordOptions {
  std::vector<std::string> topics;
  std::string output;
  std::optional<double> duration;
  std::optional<long> count;
  double wait = 3;
};

int record(const BusOptions& bus, const RecordOptions& o) {
  const std::vector<std::string>& topics = o.topics;
  const std::string& output = o.output;
  const std::optional<double>& duration = o.duration;
  const std::optional<long>& count = o.count;
  Entity participant = make_participant(bus);
  if (participant.get() <= 0) return kBadInput;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);

  // Discovery until every topic has a writer (or the wait is over).
  std::vector<Endpoint> seen;
  const auto give_up = Clock::now() + std::chrono::duration<double>(o.wait);
  for (;;) {
    seen = discover(participant.get(), 0.2);
    const bool all = std::all_of(topics.begin(), topics.end(), [&](const std::string& t) {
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
  for (const std::string& name : topics) {
    const TypeSupport* type = resolve_type(bus, name, seen);
    if (!type) return kBadInput;
    const auto [reliable, latched] = offered_qos(seen, name);
    Recorded r{{name, std::string(type->name), reliable, latched}, type, Entity(), Entity()};
    r.topic = Entity(dds_create_topic(participant.get(), type->descriptor, name.c_str(), nullptr, nullptr));
    if (r.topic.get() < 0) {
      std::cerr << "beckon record: cannot create topic '" << name << "': " << dds_strretcode(r.topic.get()) << "\n";
      return kBadInput;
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
    return kBadInput;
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
    return kFailed;
  }
  std::cerr << "beckon record: " << written << " sample(s) to " << output << "\n";
  return kOk;
}

// The writers of a recording's topics, made as they first appear, with the QoS its header
// recorded (reliable and latched as the original writers were).
class Player {
 public:
  Player(dds_entity_t participant, std::vector<recording::TopicInfo> topics)
      : participant_(participant), topics_(std::move(topics)) {}

  dds_entity_t writer_for(const recording::Sample& s, const TypeSupport& type) {
    const std::string key = s.topic + "\n" + s.type;
    if (const auto it = writers_.find(key); it != writers_.end()) return it->second.get();
    bool reliable = true, latched = false;
    for (const recording::TopicInfo& t : topics_)
      if (t.topic == s.topic) reliable = t.reliable, latched = t.latched;
    topics_made_.emplace_back(dds_create_topic(participant_, type.descriptor, s.topic.c_str(), nullptr, nullptr));
    if (topics_made_.back().get() < 0)
      throw std::runtime_error("cannot create topic '" + s.topic + "': " + dds_strretcode(topics_made_.back().get()));
    const QosPtr qos = host::make_qos(reliable ? (latched ? BECKON_QOS_STATE : BECKON_QOS_COMMAND) : BECKON_QOS_SENSOR);
    if (latched) dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 10);
    dds_qset_lifespan(qos.get(), DDS_INFINITY);  // played data is as old as the recording says
    Entity w(dds_create_writer(participant_, topics_made_.back().get(), qos.get(), nullptr));
    if (w.get() < 0) throw std::runtime_error("cannot create a writer for topic '" + s.topic + "'");
    return writers_.emplace(key, std::move(w)).first->second.get();
  }

  // Waits up to timeout_s until every writer has matched a reader; true when all have.
  bool wait_for_readers(double timeout_s) const {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const bool all = std::all_of(writers_.begin(), writers_.end(), [](const auto& w) {
        dds_publication_matched_status_t st{};
        return dds_get_publication_matched_status(w.second.get(), &st) == DDS_RETCODE_OK && st.current_count > 0;
      });
      if (all) return true;
      if (Clock::now() >= deadline || g_interrupted) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  // Lets reliable delivery finish (up to 2 s) before the writers go.
  void drain() const {
    for (const auto& [key, w] : writers_) dds_wait_for_acks(w.get(), DDS_SECS(2));
  }

 private:
  dds_entity_t participant_;
  std::vector<recording::TopicInfo> topics_;
  std::vector<Entity> topics_made_;
  std::map<std::string, Entity> writers_;
};

struct PlayOptions {
  std::string file;
  std::vector<std::string> topics;  // empty: all
  double speed = 1;
  bool loop = false;
  bool restamp = true;
  double wait = 2;  // s at most for readers to match before the first sample
};

int play(const BusOptions& bus, const PlayOptions& o) {
  // Read the whole file once first, so a broken line is reported before anything is played.
  std::vector<recording::TopicInfo> topic_info;
  std::size_t samples = 0;
  try {
    recording::Reader check(o.file);
    while (const auto s = check.next()) {
      if (!find_type(s->type)) {
        std::cerr << "beckon play: " << o.file << ":" << s->line << ": type '" << s->type << "' has no codec in this beckon\n";
        return kBadInput;
      }
      ++samples;
    }
    topic_info = check.topics();
  } catch (const recording::RecordingError& e) {
    std::cerr << "beckon play: " << e.what() << "\n";
    return kBadInput;
  }
  Entity participant = make_participant(bus);
  if (participant.get() <= 0) return kBadInput;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  Player player(participant.get(), topic_info);
  const auto wanted = [&](const recording::Sample& s) {
    return o.topics.empty() || std::find(o.topics.begin(), o.topics.end(), s.topic) != o.topics.end();
  };
  long played = 0;
  try {
    // Writers first, so readers can match before the first sample goes out; as for pub, a
    // reader learns of a writer about when the writer learns of it: a moment's grace after.
    for (recording::Reader scan(o.file); const auto s = scan.next();)
      if (wanted(*s)) player.writer_for(*s, *find_type(s->type));
    if (player.wait_for_readers(o.wait)) std::this_thread::sleep_for(std::chrono::milliseconds(200));
    do {
      recording::Reader reader(o.file);
      const auto start = Clock::now();
      std::optional<std::int64_t> first_t;
      while (const auto s = reader.next()) {
        if (g_interrupted) break;
        if (!wanted(*s)) continue;
        if (!first_t) first_t = s->t_ns;
        std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                                  static_cast<double>(s->t_ns - *first_t) / o.speed)));
        Json data = s->data;
        if (o.restamp)
          recording::restamp(data, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       std::chrono::system_clock::now().time_since_epoch()).count());
        const TypeSupport& type = *find_type(s->type);
        std::vector<std::byte> storage(type.descriptor->m_size);
        try {
          type.from_json(data, storage.data());
        } catch (const JsonError& e) {
          dds_sample_free(storage.data(), type.descriptor, DDS_FREE_CONTENTS);
          std::cerr << "beckon play: " << o.file << ":" << s->line << ": " << e.what() << " (skipped)\n";
          continue;
        }
        const bool ok = dds_write(player.writer_for(*s, type), storage.data()) >= 0;
        dds_sample_free(storage.data(), type.descriptor, DDS_FREE_CONTENTS);
        if (!ok) {
          std::cerr << "beckon play: could not write a sample of " << s->topic << "\n";
          return kFailed;
        }
        ++played;
      }
    } while (o.loop && played > 0 && !g_interrupted);
  } catch (const std::exception& e) {
    std::cerr << "beckon play: " << e.what() << "\n";
    return kFailed;
  }
  player.drain();
  std::cerr << "beckon play: " << played << " of " << samples << " sample(s) from " << o.file << "\n";
  return kOk;
}

}  // namespace

void add_bus_commands(CLI::App& beckon, Builtins& out) {
  auto bus = std::make_shared<BusOptions>();

  auto wait = std::make_shared<double>(1.5);
  CLI::App* topics_cmd = subcommand(beckon, "topics", "[--domain D] [--wait S]",
                                    "Lists live topics with their types and writer/reader counts.");
  add_bus_options(*topics_cmd, *bus, false);
  topics_cmd->add_option("--wait", *wait, "seconds to wait for discovery")->type_name("S")->check(at_least(0));
  out.push_back({topics_cmd, [bus, wait] { return topics(*bus, *wait); }});

  struct Echo {
    std::string topic;
    std::optional<long> count;
    std::optional<double> timeout;
  };
  auto e = std::make_shared<Echo>();
  CLI::App* echo_cmd = subcommand(beckon, "echo", "TOPIC [--type T] [--count N] [--timeout S] [--domain D]",
                                  "Prints each sample as one JSON line. Exit 0 after N samples or on SIGINT,\n"
                                  "1 when the timeout passes first, 2 for bad arguments.");
  echo_cmd->add_option("TOPIC", e->topic, "DDS topic name, e.g. rt/cmd_vel")->required();
  add_bus_options(*echo_cmd, *bus);
  echo_cmd->add_option("--count", e->count, "stop after N samples")->type_name("N")->check(at_least(1));
  echo_cmd->add_option("--timeout", e->timeout, "give up after S seconds (exit 1)")->type_name("S")->check(at_least(0));
  out.push_back({echo_cmd, [bus, e] { return echo(*bus, e->topic, e->count, e->timeout); }});

  struct Pub {
    std::string topic, json;
    std::optional<double> rate;
    std::optional<long> count;
  };
  auto p = std::make_shared<Pub>();
  CLI::App* pub_cmd = subcommand(beckon, "pub", "TOPIC JSON [--type T] [--rate HZ] [--count N] [--domain D]",
                                 "Publishes the JSON sample (fields left out are zero or empty) once, or N times at\n"
                                 "HZ. Types: beckon::msg::Intent, geometry_msgs::msg::dds_::Twist_, ... (see --type).\n"
                                 "NaN and Infinity may be written as the strings \"NaN\", \"Infinity\", \"-Infinity\".");
  pub_cmd->add_option("TOPIC", p->topic, "DDS topic name")->required();
  pub_cmd->add_option("JSON", p->json, "the sample as JSON")->required();
  add_bus_options(*pub_cmd, *bus);
  pub_cmd->add_option("--rate", p->rate, "publish at this rate (until --count or SIGINT)")
      ->type_name("HZ")
      ->check(at_least(1e-6));
  pub_cmd->add_option("--count", p->count, "publish N samples")->type_name("N")->check(at_least(1));
  out.push_back({pub_cmd, [bus, p] { return pub(*bus, p->topic, p->json, p->rate, p->count); }});

  auto r = std::make_shared<RecordOptions>();
  CLI::App* record_cmd =
      subcommand(beckon, "record", "TOPIC... -o FILE [--duration S] [--count N] [--wait S] [--domain D]",
                 "Writes every sample on the topics to FILE as a beckon recording (JSON lines: a header,\n"
                 "then {\"t\",\"topic\",\"type\",\"data\"} per sample) until S seconds pass, N samples are\n"
                 "written, or SIGINT. Types come from the topics' writers (waits up to --wait S for them).\n"
                 "beckon play, replay.file and skeleton.file play recordings back. Exit 0 done, 2 bad input.");
  record_cmd->add_option("TOPIC", r->topics, "topics to record")->required();
  record_cmd->add_option("-o,--output", r->output, "the recording to write")->type_name("FILE")->required();
  add_bus_options(*record_cmd, *bus);
  record_cmd->add_option("--duration", r->duration, "stop after S seconds")->type_name("S")->check(at_least(1e-9));
  record_cmd->add_option("--count", r->count, "stop after N samples")->type_name("N")->check(at_least(1));
  record_cmd->add_option("--wait", r->wait, "seconds to wait for the topics' writers")->type_name("S")->check(at_least(0));
  out.push_back({record_cmd, [bus, r] { return record(*bus, *r); }});

  auto pl = std::make_shared<PlayOptions>();
  CLI::App* play_cmd = subcommand(beckon, "play", "FILE [--topic T]... [--speed X] [--loop] [--no-restamp] [--domain D]",
                                  "Publishes a recording (beckon record, beckon run --bus-log) back onto its topics with\n"
                                  "the recorded gaps between samples and each topic's recorded QoS. Exit 0 played, 1 a\n"
                                  "write failed, 2 bad input (the file is checked whole before anything is sent).");
  play_cmd->add_option("FILE", pl->file, "the recording")->required()->check(CLI::ExistingFile);
  play_cmd->add_option("--topic", pl->topics, "play only this recorded topic (repeatable)")->type_name("T");
  play_cmd->add_option("--speed", pl->speed, "playback speed: 2 = twice as fast")->type_name("X")->check(between(0.01, 100));
  play_cmd->add_flag("--loop", pl->loop, "start again after the last sample, until SIGINT");
  play_cmd->add_flag("!--no-restamp", pl->restamp, "keep the recorded header.stamp (default: the time it is sent)");
  play_cmd->add_option("--wait", pl->wait, "seconds at most to wait for readers of every topic before the first sample")
      ->type_name("S")
      ->check(at_least(0));
  add_bus_options(*play_cmd, *bus, false);
  out.push_back({play_cmd, [bus, pl] { return play(*bus, *pl); }});
}

}  // namespace beckon::cli
