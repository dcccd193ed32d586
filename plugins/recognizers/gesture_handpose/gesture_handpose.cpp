// gesture.handpose: seed 004's static hand poses. Each depth cloud is matched with the latest
// skeleton of every tracked body; for each hand the cloud around the hand joint is cropped,
// clustered, described by its VFH and voted on by the k nearest models of a trained database
// (lib/handpose). One beckon::msg::HandPose per body, hand and cloud, with the hand's zone.
#include <chrono>
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "beckon/cloud/pointcloud2.hpp"
#include "beckon/handpose/training.hpp"
#include "beckon/files/files.hpp"
#include "beckon/plugin.hpp"
#include "beckon/pointing/body.hpp"

#ifndef BECKON_HANDPOSE_DB_DIRS
#error "BECKON_HANDPOSE_DB_DIRS must name the folders of the shipped hand-pose database"
#endif

namespace {

namespace fs = std::filesystem;
namespace hp = beckon::handpose;
namespace pt = beckon::pointing;

constexpr const char* kShippedDatabase = "charlie-poses.json";

// The configured database, or the shipped one from the source tree or the install prefix.
fs::path database_path(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (auto found = beckon::files::find_in_folders(BECKON_HANDPOSE_DB_DIRS, kShippedDatabase)) return *found;
  throw std::runtime_error(std::string("parameter 'database' is empty and the shipped ") + kShippedDatabase +
                           " was not found in " + BECKON_HANDPOSE_DB_DIRS);
}

constexpr std::size_t kMaxBodies =
    16;  // the oldest is forgotten past this, so memory stays bounded

}  // namespace

class GestureHandpose : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "gesture.handpose",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description =
            "Static hand poses from a depth cloud and the skeleton (seed 004): the points within "
            "24 cm of each hand joint, clustered, described by their VFH and named by a "
            "distance-weighted 10-NN vote over a trained database, with a confidence, a "
            "rejection when no model is near, and the hand's zone.",
        .license = "Apache-2.0",
        .params = {Param::path("database", "",
                               "hand-pose database (beckon handpose train); empty = the shipped "
                               "one: closed, one, victory, five (the commands) and three, "
                               "thumbs_up, pointing of either hand, trained on synthetic people"),
                   Param::integer("k", 10, "models that vote").range(1, 100),
                   Param::string("index", "brute_force", "how the nearest models are found")
                       .one_of({"brute_force", "kdtree"}),
                   Param::string("hands", "both", "which hands are classified")
                       .one_of({"both", "left", "right"}),
                   Param::real("max_skew", 0.2,
                               "a skeleton older or newer than this, against the cloud's stamp, "
                               "is not used for it")
                       .range(0, 5)
                       .unit("s"),
                   Param::real("min_confidence", 0.5,
                               "hand joints tracked with less confidence are not classified")
                       .range(0, 1)},
        .topics = {
            beckon::reads<beckon_msg_Skeleton>("skeleton", "humans/bodies/skeleton",
                                               beckon::Qos::sensor, "bodies in the cloud's frame"),
            beckon::reads<sensor_msgs_msg_dds__PointCloud2_>(
                "cloud", "sensors/cloud", beckon::Qos::sensor,
                "depth clouds with x, y, z float32, in the skeleton's frame"),
            beckon::writes<beckon_msg_HandPose>("handpose", "humans/bodies/handpose",
                                                beckon::Qos::sensor, "per body, hand and cloud")}};
  }

  void on_configure() override {
    const fs::path file = database_path(param<std::string>("database"));
    hp::Database db;
    try {
      db = hp::Database::load(file);
    } catch (const hp::DatabaseError& e) {
      throw std::runtime_error(std::string("database: ") + e.what());
    }
    const std::string index = param<std::string>("index");
    classifier_.emplace(std::move(db),
                        hp::ClassifierOptions{.k = static_cast<int>(param<std::int64_t>("k")),
                                              .index = *hp::parse_index(index)});
    const std::string hands = param<std::string>("hands");
    left_ = hands != "right";
    right_ = hands != "left";
    max_skew_ns_ = static_cast<std::int64_t>(param<double>("max_skew") * 1e9);
    min_confidence_ = param<double>("min_confidence");
    bodies_.clear();
    const auto& d = classifier_->database();
    log_info(d.models.size(), " models of ", d.labels().size(), " poses from ", file.string(), ", ",
             hp::to_string(d.distance), " distance, ", index, ", rejection beyond ",
             d.reject_distance);
    handpose_ = publisher<beckon_msg_HandPose>("handpose");
    subscribe<beckon_msg_Skeleton>("skeleton",
                                   [this](const beckon_msg_Skeleton& s) { on_skeleton(s); });
    subscribe<sensor_msgs_msg_dds__PointCloud2_>(
        "cloud", [this](const sensor_msgs_msg_dds__PointCloud2_& c) { on_cloud(c); });
  }

  void on_deactivate() override {
    bodies_.clear();
    pending_.clear();
    newest_skeleton_ns_ = 0;
  }
  void on_cleanup() override {
    bodies_.clear();
    pending_.clear();
    classifier_.reset();
  }

 private:
  // One skeleton frame of a body.
  struct BodyFrame {
    pt::Body body;
    std::string label;  // labelled recordings (evaluation)
  };
  struct BodyState {
    std::deque<BodyFrame> frames;  // the latest few, oldest first
    std::uint64_t last_heard = 0;
  };
  // A cloud waiting for the skeletons of its moment: the skeleton and the cloud of one camera
  // frame come on two topics, in either order.
  struct PendingCloud {
    beckon::geometry::OrganisedCloud cloud;
    std::int64_t stamp = 0;
    std::string frame_id;
  };
  static constexpr std::size_t kFramesKept = 8;
  static constexpr std::size_t kCloudsWaiting = 2;

  void on_skeleton(const beckon_msg_Skeleton& s) {
    if (!beckon::type_support_of<beckon_msg_Skeleton>().all_finite(&s)) {
      reject("skeleton", "non-finite joint");
      return;
    }
    const std::string body_id(beckon::str(s.body_id));
    auto it = bodies_.find(body_id);
    if (it == bodies_.end()) {
      if (bodies_.size() >= kMaxBodies) {
        auto oldest = bodies_.begin();
        for (auto b = bodies_.begin(); b != bodies_.end(); ++b)
          if (b->second.last_heard < oldest->second.last_heard) oldest = b;
        bodies_.erase(oldest);
      }
      it = bodies_.emplace(body_id, BodyState{}).first;
    }
    it->second.frames.push_back({pt::body_of(s), std::string(beckon::str(s.label))});
    if (it->second.frames.size() > kFramesKept) it->second.frames.pop_front();
    it->second.last_heard = ++heard_;
    newest_skeleton_ns_ = std::max(newest_skeleton_ns_, it->second.frames.back().body.time_ns);
    // A cloud is classified once a skeleton of its moment or later has come.
    while (!pending_.empty() && newest_skeleton_ns_ >= pending_.front().stamp) classify_front();
  }

  void on_cloud(const sensor_msgs_msg_dds__PointCloud2_& msg) {
    PendingCloud c;
    try {
      c.cloud = beckon::cloud::from_pointcloud2(msg);
    } catch (const beckon::cloud::CloudError& e) {
      reject("cloud", e.what());
      return;
    }
    c.stamp = beckon::stamp_ns(msg.header_);
    c.frame_id = std::string(beckon::str(msg.header_.frame_id_));
    pending_.push_back(std::move(c));
    // Skeletons already there for it, or too many waiting (a tracker that stopped): go on with
    // the nearest skeletons there are.
    while (!pending_.empty() &&
           (newest_skeleton_ns_ >= pending_.front().stamp || pending_.size() > kCloudsWaiting))
      classify_front();
  }

  void classify_front() {
    const PendingCloud c = std::move(pending_.front());
    pending_.pop_front();
    for (const auto& [body_id, state] : bodies_) {
      // The body's frame nearest the cloud's moment, if near enough.
      const BodyFrame* best = nullptr;
      std::int64_t best_dt = max_skew_ns_ + 1;
      for (const BodyFrame& f : state.frames)
        if (const std::int64_t dt = std::llabs(f.body.time_ns - c.stamp); dt < best_dt)
          best_dt = dt, best = &f;
      if (!best) continue;  // stale or ahead
      if (left_) classify(c, body_id, *best, pt::Side::left);
      if (right_) classify(c, body_id, *best, pt::Side::right);
    }
  }

  void classify(const PendingCloud& c, const std::string& body_id, const BodyFrame& state,
                pt::Side side) {
    const pt::Arm& arm = side == pt::Side::left ? state.body.left : state.body.right;
    // The Kinect's hand joint; a tracker without one gives the wrist, which is near enough for a
    // 24 cm crop.
    const pt::Joint& joint = arm.hand.usable(min_confidence_) ? arm.hand : arm.wrist;
    if (!joint.usable(min_confidence_)) return;
    const auto point = [](const pt::Joint& j) {
      return beckon::geometry::Point3f{static_cast<float>(j.x), static_cast<float>(j.y),
                                       static_cast<float>(j.z)};
    };
    hp::ArmJoints joints{point(joint), std::nullopt, std::nullopt};
    // The forearm's direction for the wrist cut, when the tracker gives both joints.
    if (&joint != &arm.wrist && arm.wrist.usable(min_confidence_) &&
        arm.elbow.usable(min_confidence_)) {
      joints.wrist = point(arm.wrist);
      joints.elbow = point(arm.elbow);
    }
    const hp::Recognition r = hp::recognise(*classifier_, c.cloud, joints);

    beckon::Sample<beckon_msg_HandPose> m;
    beckon::set_stamp(m->header, c.stamp, c.frame_id);
    beckon::assign(m->body_id, body_id);
    beckon::assign(m->hand, pt::to_string(side));
    beckon::assign(m->label, r.vote.label);
    m->confidence = r.vote.confidence;
    m->rejected = r.vote.rejected;
    beckon::assign(m->reason, r.vote.reason);
    beckon::assign(m->zone, pt::to_string(pt::hand_zone(joint, state.body, min_confidence_)));
    m->position.x_ = joint.x;
    m->position.y_ = joint.y;
    m->position.z_ = joint.z;
    if (const auto n = static_cast<std::uint32_t>(r.vote.distribution.size()); n > 0) {
      auto& d = m->distribution;
      d._buffer = static_cast<beckon_msg_ClassScore*>(dds_alloc(sizeof(beckon_msg_ClassScore) * n));
      d._maximum = d._length = n;
      d._release = true;
      for (std::uint32_t i = 0; i < n; ++i) {
        beckon::assign(d._buffer[i].label, r.vote.distribution[i].first);
        d._buffer[i].probability = r.vote.distribution[i].second;
        d._buffer[i].distance = -1;  // the vote has shares, not one distance per class
      }
    }
    m->points = static_cast<std::uint32_t>(r.points);
    m->nearest_distance = r.vote.nearest;
    beckon::assign(m->expected, state.label);
    beckon::assign(m->source, name());
    if (!handpose_.publish(*m)) log_warn("could not publish a hand pose");
  }

  std::optional<hp::Classifier> classifier_;
  std::map<std::string, BodyState> bodies_;
  std::deque<PendingCloud> pending_;
  std::int64_t newest_skeleton_ns_ = 0;
  std::uint64_t heard_ = 0;
  bool left_ = true, right_ = true;
  std::int64_t max_skew_ns_ = 200'000'000;
  double min_confidence_ = 0.5;
  beckon::Publisher<beckon_msg_HandPose> handpose_;
};

BECKON_PLUGIN(GestureHandpose)
