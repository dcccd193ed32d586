// gesture.dtw: skeleton frames -> segments (resting pose, or the clips of a replayed set) ->
// exact nearest-template DTW -> a Gesture with label, confidence and the distribution over
// every class of the template database.
#include <filesystem>
#include <map>
#include <optional>

#include "beckon/files/files.hpp"
#include "beckon/plugin.hpp"
#include "beckon/gesture/database.hpp"
#include "beckon/gesture/recognizer.hpp"
#include "beckon/gesture/segmenter.hpp"
#include "beckon/skeleton/bridge.hpp"

#ifndef BECKON_GESTURE_DB_DIRS
#error "BECKON_GESTURE_DB_DIRS must name the folders of the shipped template databases"
#endif

namespace {

namespace fs = std::filesystem;
using namespace beckon::gesture;
using namespace beckon::skeleton;

constexpr const char* kShippedDatabase = "msr-action3d.json";

// The configured database, or the shipped one from the source tree or the install prefix.
fs::path database_path(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (auto found = beckon::files::find_in_folders(BECKON_GESTURE_DB_DIRS, kShippedDatabase)) return *found;
  throw std::runtime_error(std::string("parameter 'database' is empty and the shipped ") + kShippedDatabase +
                           " was not found in " + BECKON_GESTURE_DB_DIRS);
}

class GestureDtw : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "gesture.dtw",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description =
            "Recognises arm gestures in skeleton frames: segments them at the resting pose (or "
            "takes "
            "replayed clips whole) and finds the nearest template of a database by exact DTW.",
        .license = "Apache-2.0",
        .params = {Param::path("database", "",
                               "template database (beckon gesture train); empty = the shipped "
                               "MSR Action3D one"),
                   Param::string("segmentation", "rest",
                                 "rest: gestures start and end at the resting pose; "
                                 "clips: each replayed clip (Skeleton.clip_id) is one")
                       .one_of({"rest", "clips"}),
                   Param::real("rest_angle", 30,
                               "an arm rests when shoulder->hand is this close to straight down")
                       .range(5, 90)
                       .unit("deg"),
                   Param::real("rest_hold", 0.2, "rest this long ends a gesture")
                       .range(0.01, 5)
                       .unit("s"),
                   Param::real("min_duration", 0.4, "shorter movements are ignored")
                       .range(0, 60)
                       .unit("s"),
                   Param::real("max_duration", 6.0, "longer segments are rejected")
                       .range(0.1, 600)
                       .unit("s"),
                   Param::real("timeout", 10.0, "moving this long without rest: dropped")
                       .range(0.1, 3600)
                       .unit("s"),
                   Param::integer("band", -1, "Sakoe-Chiba half-width in frames, -1 = none")
                       .range(-1, 10000),
                   Param::real("reject_distance", -1,
                               "nearest distance above it = rejected; -1 = the database's, "
                               "0 = never")
                       .range(-1, 1e9),
                   Param::real("min_confidence", 0.3,
                               "best class share below it = rejected as ambiguous")
                       .range(0, 1),
                   Param::real("sharpness", 10,
                               "distribution: share ~ exp(-sharpness (d/d_best - 1))")
                       .range(0.1, 1000),
                   Param::real("relevance", 0.25,
                               "classes beyond (1 + relevance) x the best distance get no share")
                       .range(0, 10)},
        .topics = {beckon::reads<beckon_msg_Skeleton>("skeleton", "humans/bodies/skeleton",
                                                      beckon::Qos::sensor),
                   beckon::writes<beckon_msg_Gesture>(
                       "gesture", "humans/bodies/gesture", beckon::Qos::command,
                       "one per segment: recognised or rejected, with the distribution")}};
  }

  void on_configure() override {
    const fs::path db_file = database_path(param<std::string>("database"));
    TemplateDatabase db;
    try {
      db = load_database(db_file);
    } catch (const DatabaseError& e) {
      throw std::runtime_error(e.what());
    }
    RecognizerOptions r;
    r.band = param<int>("band");
    r.reject_distance = param<double>("reject_distance");
    r.min_confidence = param<double>("min_confidence");
    r.sharpness = param<double>("sharpness");
    r.relevance = param<double>("relevance");
    const std::size_t templates = db.templates.size();
    recognizer_.emplace(std::move(db), r);
    segmentation_clips_ = param<std::string>("segmentation") == "clips";
    seg_.rest_angle_deg = static_cast<float>(param<double>("rest_angle"));
    seg_.rest_hold_s = param<double>("rest_hold");
    seg_.min_duration_s = param<double>("min_duration");
    seg_.max_duration_s = param<double>("max_duration");
    seg_.timeout_s = param<double>("timeout");
    if (seg_.max_duration_s < seg_.min_duration_s) throw std::runtime_error("max_duration is below min_duration");
    if (seg_.timeout_s < seg_.max_duration_s) throw std::runtime_error("timeout is below max_duration");
    bodies_.clear();
    out_ = publisher<beckon_msg_Gesture>("gesture");
    subscribe<beckon_msg_Skeleton>("skeleton", [this](const beckon_msg_Skeleton& s) { on_skeleton(s); });
    log_info("database ", db_file.string(), ": ", templates, " templates, reject_distance ",
             recognizer_->reject_distance());
  }

  void on_cleanup() override {
    recognizer_.reset();
    bodies_.clear();
  }

 private:
  struct Body {
    explicit Body(const SegmenterOptions& o) : segmenter(o) {}
    RestSegmenter segmenter;
    // the clip being collected (clips mode), or the clip a gesture started in (rest mode)
    std::string clip_id, label;
    std::vector<SkeletonFrame> frames;
    std::int64_t first_ns = 0, last_ns = 0;
    bool overflow = false;  // longer than max_duration: frames no longer kept
    std::int64_t seen_ns = 0;  // stamp of its latest frame
  };
  static constexpr std::int64_t kForgetNs = 60'000'000'000;  // 1 min unseen

  void on_skeleton(const beckon_msg_Skeleton& s) {
    const std::string body_id(beckon::str(s.body_id));
    const std::int64_t t = beckon::stamp_ns(s.header);
    // Trackers hand out a new id for every person they pick up: bodies not seen for a while are
    // forgotten, so the map does not grow over a long run.
    std::erase_if(bodies_, [&](const auto& b) { return b.first != body_id && t - b.second.seen_ns > kForgetNs; });
    auto it = bodies_.find(body_id);
    if (it == bodies_.end()) it = bodies_.emplace(body_id, Body(seg_)).first;
    Body& body = it->second;
    body.seen_ns = t;
    const SkeletonFrame frame = frame_of(s);  // non-finite joints become untracked here
    if (segmentation_clips_) on_clip_frame(body_id, body, s, frame, t);
    else on_stream_frame(body_id, body, s, frame, t);
  }

  void on_stream_frame(const std::string& body_id, Body& body, const beckon_msg_Skeleton& s,
                       const SkeletonFrame& frame, std::int64_t t) {
    const SegmentEvent e = body.segmenter.push(frame, t);
    // The clip (and label) a gesture belongs to, for evaluation: the first replayed clip seen
    // while it lasts (the frame that ends it may be a held frame between clips).
    if (e == SegmentEvent::started) body.clip_id.clear(), body.label.clear();
    if (body.clip_id.empty() && s.clip_id && *s.clip_id) body.clip_id = s.clip_id, body.label = beckon::str(s.label);
    switch (e) {
      case SegmentEvent::finished: {
        Segment seg = body.segmenter.take();
        publish(body_id, recognizer_->recognize(seg.frames), seg.start_ns, seg.end_ns, body.clip_id, body.label);
        break;
      }
      case SegmentEvent::too_long: {
        Recognition r;
        char text[128];
        std::snprintf(text, sizeof text, "segment of %.1f s is longer than max_duration %.1f s",
                      body.segmenter.last_duration_s(), seg_.max_duration_s);
        r.reason = text;
        publish(body_id, r, t, t, body.clip_id, body.label);
        break;
      }
      case SegmentEvent::timed_out: log_info(body_id, ": no resting pose within the timeout; waiting for rest"); break;
      case SegmentEvent::too_short: log_debug(body_id, ": movement too short for a gesture"); break;
      default: break;
    }
  }

  void on_clip_frame(const std::string& body_id, Body& body, const beckon_msg_Skeleton& s,
                     const SkeletonFrame& frame, std::int64_t t) {
    const std::string clip_id(beckon::str(s.clip_id));
    if (clip_id.empty()) return;  // frames between clips
    if (clip_id != body.clip_id) {
      if (!body.frames.empty()) log_warn(body_id, ": clip ", body.clip_id, " ended without end_of_clip (dropped)");
      body.clip_id = clip_id;
      body.label = beckon::str(s.label);
      body.frames.clear();
      body.overflow = false;
      body.first_ns = t;
    }
    body.last_ns = t;
    if (!body.overflow) {
      if (static_cast<double>(t - body.first_ns) * 1e-9 > seg_.max_duration_s) {
        body.overflow = true;  // a ten-minute clip must not fill memory
        body.frames.clear();
        body.frames.shrink_to_fit();
      } else {
        body.frames.push_back(frame);
      }
    }
    if (!s.end_of_clip) return;
    Recognition r;
    if (body.overflow) {
      char text[128];
      std::snprintf(text, sizeof text, "clip of %.1f s is longer than max_duration %.1f s",
                    static_cast<double>(body.last_ns - body.first_ns) * 1e-9, seg_.max_duration_s);
      r.reason = text;
    } else {
      r = recognizer_->recognize(body.frames);
    }
    publish(body_id, r, body.first_ns, body.last_ns, body.clip_id, body.label);
    body.clip_id.clear();
    body.frames.clear();
  }

  void publish(const std::string& body_id, const Recognition& r, std::int64_t start_ns, std::int64_t end_ns,
               std::string_view clip_id, std::string_view expected) {
    beckon::Sample<beckon_msg_Gesture> g;
    beckon::set_stamp(g->header, now_ns(), "");
    beckon::assign(g->body_id, body_id);
    beckon::assign(g->label, r.rejected ? "" : r.label);
    g->confidence = r.confidence;
    g->rejected = r.rejected;
    beckon::assign(g->reason, r.reason);
    const auto n = static_cast<std::uint32_t>(r.distribution.size());
    if (n > 0) {
      g->distribution._buffer = static_cast<beckon_msg_ClassScore*>(dds_alloc(sizeof(beckon_msg_ClassScore) * n));
      g->distribution._maximum = g->distribution._length = n;
      g->distribution._release = true;
      for (std::uint32_t i = 0; i < n; ++i) {
        beckon::assign(g->distribution._buffer[i].label, r.distribution[i].label);
        g->distribution._buffer[i].probability = r.distribution[i].probability;
        // Command topics carry finite numbers only: -1 = no distance known.
        const double d = r.distribution[i].distance;
        g->distribution._buffer[i].distance = std::isfinite(d) ? d : -1;
      }
    }
    g->start_ns = start_ns;
    g->end_ns = end_ns;
    beckon::assign(g->clip_id, clip_id);
    beckon::assign(g->expected, expected);
    beckon::assign(g->source, name());
    out_.publish(*g);
    if (r.rejected) log_info("rejected (", r.reason, ")", expected.empty() ? "" : " expected ", expected);
    else log_info("gesture ", r.label, " confidence ", r.confidence, expected.empty() ? "" : " expected ", expected);
  }

  std::optional<Recognizer> recognizer_;
  SegmenterOptions seg_;
  bool segmentation_clips_ = false;
  std::map<std::string, Body> bodies_;
  beckon::Publisher<beckon_msg_Gesture> out_;
};

}  // namespace

BECKON_PLUGIN(GestureDtw)
