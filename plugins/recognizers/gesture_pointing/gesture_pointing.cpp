// gesture.pointing: where a body points. Per body_id, every Skeleton frame goes through the
// geometry in pointing.hpp; a pointing held steady for hold_time is published once as a
// beckon::msg::Pointing, and the zone of each hand (above the neck, between neck and hips, below
// the hips) as a beckon::msg::HandZones whenever it changes.
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "beckon/plugin.hpp"
#include "beckon/pointing/pointing.hpp"
#include "beckon/pointing/body.hpp"

namespace {

namespace pt = beckon::pointing;

// Bodies come and go under new ids; beyond this many the one heard from longest ago is forgotten,
// so memory stays bounded however long a deployment runs.
constexpr std::size_t kMaxBodies = 64;

}  // namespace

class GesturePointing : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "gesture.pointing",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description =
            "Where a body points, from its skeleton: the arm that is extended and raised, its "
            "ground-plane angle (negative = to the left) and 3D ray, published once it has been "
            "held steady; and which zone each hand is in (above the neck, between neck and "
            "hips, below the hips) whenever that changes.",
        .license = "Apache-2.0",
        .params = {Param::real(
                       "hold_time", 0.5,
                       "the ray must stay within steady_angle this long (frame time) before "
                       "the pointing is published")
                       .range(0, 10)
                       .unit("s"),
                   Param::real("steady_angle", 5.0,
                               "how far the ray may wander from where the hold began")
                       .range(0.5, 45)
                       .unit("deg"),
                   Param::real("min_extension", 0.9,
                               "straightness an arm needs to point: |shoulder->wrist| / "
                               "(|shoulder->elbow| + |elbow->wrist|)")
                       .range(0.5, 1),
                   Param::real("min_confidence", 0.5,
                               "joints tracked with less confidence count as missing")
                       .range(0, 1),
                   Param::real(
                       "raise_angle", 30.0,
                       "shoulder->hand must be this far from straight down (an arm at rest) "
                       "and from straight up")
                       .range(0, 80)
                       .unit("deg"),
                   Param::string("vector", "shoulder-hand",
                                 "the vector whose ground-plane projection gives the angle")
                       .one_of({"shoulder-hand", "elbow-hand"})},
        .topics = {beckon::reads<beckon_msg_Skeleton>("skeleton", "humans/bodies/skeleton",
                                                      beckon::Qos::sensor,
                                                      "bodies in the sensor frame, any joints"),
                   beckon::writes<beckon_msg_Pointing>("pointing", "humans/bodies/pointing",
                                                       beckon::Qos::command,
                                                       "one per steady pointing (hold)"),
                   beckon::writes<beckon_msg_HandZones>("zones", "humans/bodies/hand_zones",
                                                        beckon::Qos::state,
                                                        "a body's hand zones, when one changes")}};
  }

  void on_configure() override {
    pt::Options o;
    o.hold_time_s = param<double>("hold_time");
    o.steady_angle_deg = param<double>("steady_angle");
    o.min_extension = param<double>("min_extension");
    o.min_confidence = param<double>("min_confidence");
    o.min_raise_deg = param<double>("raise_angle");
    const std::string vector = param<std::string>("vector");
    const std::optional<pt::AngleVector> v = pt::parse_angle_vector(vector);
    if (!v)
      throw std::runtime_error("vector: '" + vector + "' is neither shoulder-hand nor elbow-hand");
    o.vector = *v;
    try {
      pt::validate(o);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("gesture.pointing: ") + e.what());
    }
    options_ = o;
    bodies_.clear();
    log_info("hold ", o.hold_time_s, " s within ", o.steady_angle_deg,
             " deg, extension >= ", o.min_extension, ", raised >= ", o.min_raise_deg,
             " deg, angle from ", pt::to_string(o.vector));
    pointing_ = publisher<beckon_msg_Pointing>("pointing");
    zones_ = publisher<beckon_msg_HandZones>("zones");
    subscribe<beckon_msg_Skeleton>("skeleton",
                                   [this](const beckon_msg_Skeleton& s) { on_skeleton(s); });
  }

  void on_deactivate() override { bodies_.clear(); }  // holds do not survive a pause
  void on_cleanup() override { bodies_.clear(); }

 private:
  struct BodyState {
    pt::Tracker tracker;
    std::uint64_t last_heard = 0;  // arrival counter, for forgetting the oldest body
  };

  void on_skeleton(const beckon_msg_Skeleton& s) {
    // Sensor QoS carries no finiteness check: a NaN never reaches the geometry.
    if (!beckon::type_support_of<beckon_msg_Skeleton>().all_finite(&s)) {
      reject("skeleton", "non-finite joint");
      return;
    }
    const std::string_view body_id = beckon::str(s.body_id);
    BodyState& state = state_of(body_id);
    state.last_heard = ++heard_;
    const pt::Update u = state.tracker.update(pt::body_of(s));
    if (u.zones_changed) publish_zones(s, u.frame);
    if (u.pointing) publish_pointing(s, *u.pointing);
  }

  BodyState& state_of(std::string_view body_id) {
    if (const auto it = bodies_.find(body_id); it != bodies_.end()) return it->second;
    if (bodies_.size() >= kMaxBodies) {
      auto oldest = bodies_.begin();
      for (auto it = bodies_.begin(); it != bodies_.end(); ++it)
        if (it->second.last_heard < oldest->second.last_heard) oldest = it;
      bodies_.erase(oldest);
    }
    return bodies_.emplace(std::string(body_id), BodyState{pt::Tracker(options_), 0}).first->second;
  }

  void publish_pointing(const beckon_msg_Skeleton& s, const pt::Pointing& p) {
    beckon::Sample<beckon_msg_Pointing> m;
    beckon::set_stamp(m->header, p.time_ns, beckon::str(s.header.frame_id_));
    beckon::assign(m->body_id, beckon::str(s.body_id));
    beckon::assign(m->hand, pt::to_string(p.side));
    m->angle = p.angle;
    m->origin.x_ = p.origin.x;
    m->origin.y_ = p.origin.y;
    m->origin.z_ = p.origin.z;
    m->ray.x_ = p.ray.x;
    m->ray.y_ = p.ray.y;
    m->ray.z_ = p.ray.z;
    m->confidence = p.confidence;
    m->held = p.held_s;
    beckon::assign(m->source, name());
    log_info("body '", beckon::printable(beckon::str(s.body_id), 40), "' points with the ",
             pt::to_string(p.side), " arm at ", beckon::geometry::degrees(p.angle), " deg, confidence ",
             p.confidence, ", held ", p.held_s, " s");
    if (!pointing_.publish(*m)) log_warn("could not publish a pointing");
  }

  void publish_zones(const beckon_msg_Skeleton& s, const pt::FrameAnalysis& f) {
    beckon::Sample<beckon_msg_HandZones> m;
    beckon::set_stamp(m->header, beckon::stamp_ns(s.header), beckon::str(s.header.frame_id_));
    beckon::assign(m->body_id, beckon::str(s.body_id));
    beckon::assign(m->left, pt::to_string(f.left_zone));
    beckon::assign(m->right, pt::to_string(f.right_zone));
    beckon::assign(m->source, name());
    log_debug("body '", beckon::printable(beckon::str(s.body_id), 40), "' hands: left ",
              pt::to_string(f.left_zone), ", right ", pt::to_string(f.right_zone));
    if (!zones_.publish(*m)) log_warn("could not publish hand zones");
  }

  pt::Options options_;
  std::map<std::string, BodyState, std::less<>> bodies_;
  std::uint64_t heard_ = 0;
  beckon::Publisher<beckon_msg_Pointing> pointing_;
  beckon::Publisher<beckon_msg_HandZones> zones_;
};

BECKON_PLUGIN(GesturePointing)
