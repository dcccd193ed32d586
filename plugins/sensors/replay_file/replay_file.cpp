// replay.file: plays a beckon recording (`beckon record`, `beckon run --bus-log`) back onto the
// bus: every sample on its recorded topic (or a remapped one), with the recorded gaps between
// samples, under the host clock (so `clock: replay` plays it deterministically, in virtual time).
#include <map>
#include <memory>

#include "beckon/plugin.hpp"
#include "beckon/recording/recording.hpp"

namespace {

using beckon::Json;
namespace rec = beckon::recording;

// One zeroed sample of a run-time type; frees what from_json allocated.
class DynamicSample {
 public:
  explicit DynamicSample(const beckon::TypeSupport& type) : type_(type), data_(dds_alloc(type.descriptor->m_size)) {}
  ~DynamicSample() { dds_sample_free(data_, type_.descriptor, DDS_FREE_ALL); }
  DynamicSample(const DynamicSample&) = delete;
  DynamicSample& operator=(const DynamicSample&) = delete;
  void* get() { return data_; }

 private:
  const beckon::TypeSupport& type_;
  void* data_;
};

class ReplayFile : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "replay.file",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Plays a beckon recording (beckon record, beckon run --bus-log) back onto its topics, "
            "with the recorded timing, once or looped.",
        .license = "Apache-2.0",
        .params = {Param::path("file", "", "the recording (JSON lines); empty = play nothing"),
                   Param::list("topics", Json::array(), "recorded topics to play; empty = all"),
                   Param::map("remap", Json::object(), "recorded topic -> topic to publish it on"),
                   Param::boolean("realtime", true, "keep the recorded gaps (false: back to back)"),
                   Param::real("speed", 1.0, "playback speed: 2 = twice as fast").range(0.01, 100),
                   Param::boolean("restamp", true,
                                  "set header.stamp of each sample to the host time it is sent"),
                   Param::boolean("loop", false,
                                  "start again after the last sample (input never finishes)")},
        .topics = {}};
  }

  void on_configure() override {
    file_ = param<std::string>("file");
    topics_ = param<std::vector<std::string>>("topics");
    remap_.clear();
    const Json remap = param_json("remap");  // kept alive: the loop walks into it
    for (const auto& [from, to] : beckon::json::to_object(remap)) {
      if (!to.is_string() || beckon::json::to_string(to).empty())
        throw std::runtime_error("remap: '" + from + "' must map to a topic name");
      remap_[from] = beckon::json::to_string(to);
    }
    realtime_ = param<bool>("realtime");
    speed_ = param<double>("speed");
    restamp_ = param<bool>("restamp");
    loop_ = param<bool>("loop");
    writers_by_topic_.clear();
    played_ = 0;
    if (file_.empty()) {
      log_warn("no file: nothing to play");
      next_ = after(beckon::nanoseconds(0), [this] { input_finished(); });
      return;
    }
    // Read the whole file once now, so a broken line is reported before anything is played.
    std::size_t samples = 0;
    rec::Reader check(file_);
    while (const auto s = check.next()) {
      if (!beckon::find_type(s->type))
        throw std::runtime_error(file_ + ":" + std::to_string(s->line) + ": type '" + s->type + "' has no codec in this beckon");
      ++samples;
    }
    if (samples == 0) log_warn(file_, " holds no samples");
    topic_info_ = check.topics();
    open();
    next_ = after(beckon::nanoseconds(0), [this] { play(); });
  }

  void on_cleanup() override {
    reader_.reset();
    pending_.reset();
    writers_by_topic_.clear();
  }

 private:
  void open() {
    reader_ = std::make_unique<rec::Reader>(file_);
    pending_ = next_wanted();
    first_t_ = pending_ ? pending_->t_ns : 0;
    start_ns_ = now_ns();
  }

  std::optional<rec::Sample> next_wanted() {
    while (auto s = reader_->next())
      if (topics_.empty() || std::find(topics_.begin(), topics_.end(), s->topic) != topics_.end()) return s;
    return std::nullopt;
  }

  dds_entity_t writer_for(const rec::Sample& s, const beckon::TypeSupport& type) {
    const std::string topic = remap_.count(s.topic) ? remap_.at(s.topic) : s.topic;
    const std::string key = topic + "\n" + s.type;
    if (const auto it = writers_by_topic_.find(key); it != writers_by_topic_.end()) return it->second;
    bool reliable = true, latched = false;
    for (const rec::TopicInfo& t : topic_info_)
      if (t.topic == s.topic) reliable = t.reliable, latched = t.latched;
    const dds_entity_t w = dynamic_writer(type, topic, reliable ? beckon::Qos::command : beckon::Qos::sensor, latched);
    writers_by_topic_[key] = w;
    return w;
  }

  void play() {
    // Everything due now goes out; then wait for the next sample's time.
    while (pending_) {
      const std::int64_t due = start_ns_ + static_cast<std::int64_t>(static_cast<double>(pending_->t_ns - first_t_) / speed_);
      if (realtime_ && due > now_ns()) {
        next_ = after(beckon::nanoseconds(due - now_ns()), [this] { play(); });
        return;
      }
      publish(*pending_);
      pending_ = next_wanted();
    }
    if (loop_ && played_ > 0) {
      open();
      next_ = after(beckon::nanoseconds(realtime_ ? 1'000'000 : 0), [this] { play(); });
      return;
    }
    log_info("played ", played_, " sample(s) from ", file_);
    input_finished();
  }

  void publish(rec::Sample& s) {
    const beckon::TypeSupport& type = *beckon::find_type(s.type);  // checked at configure
    if (restamp_) rec::restamp(s.data, now_ns());
    DynamicSample sample(type);
    try {
      type.from_json(s.data, sample.get());
    } catch (const beckon::JsonError& e) {
      log_error(file_, ":", s.line, ": ", e.what(), " (skipped)");
      return;
    }
    if (dds_write(writer_for(s, type), sample.get()) < 0) log_warn("could not write a sample of ", s.topic);
    ++played_;
  }

  std::string file_;
  std::vector<std::string> topics_;
  std::map<std::string, std::string> remap_;
  bool realtime_ = true, restamp_ = true, loop_ = false;
  double speed_ = 1;
  std::vector<rec::TopicInfo> topic_info_;
  std::unique_ptr<rec::Reader> reader_;
  std::optional<rec::Sample> pending_;
  std::int64_t first_t_ = 0, start_ns_ = 0;
  std::map<std::string, dds_entity_t> writers_by_topic_;
  std::size_t played_ = 0;
  beckon::Timer next_;  // the next sample (or the end), when it is due
};

}  // namespace

BECKON_PLUGIN(ReplayFile)
