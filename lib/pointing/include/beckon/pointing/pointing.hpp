// The geometry of gesture.pointing, free of DDS so the unit tests and benchmarks drive it directly:
// where an arm points (seed 000's ground-plane angle, seed 003's shoulder-elbow-wrist ray), which
// arm points, when a pointing has been held steady long enough to count, and which zone each hand
// is in relative to the body (seed 004). Nothing here allocates; Tracker::update() is a few
// hundred nanoseconds.
//
// Frame: the Skeleton sensor frame (REP 103): x ahead of the sensor, y to its left, z up, metres.
// Angles on the ground plane are measured from +x with seed 000's sign: negative = to the left,
// positive = to the right, i.e. angle = -atan2(v_y, v_x).
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "beckon/geometry/angles.hpp"

namespace beckon::pointing {


struct Vec3 {
  double x = 0, y = 0, z = 0;
};

// One joint: position (m, sensor frame) and tracking confidence 0..1 (0 = not tracked).
struct Joint {
  double x = 0, y = 0, z = 0;
  double confidence = 0;
  // Tracked with at least min_confidence, and every number finite.
  bool usable(double min_confidence) const;
  Vec3 position() const { return {x, y, z}; }
};

struct Arm {
  Joint shoulder, elbow, wrist, hand;
};

// One frame of one body. Joints left at their default have confidence 0: not tracked.
struct Body {
  Arm left, right;
  Joint neck, hip_center, left_hip, right_hip, head;
  std::int64_t time_ns = 0;  // capture time of the frame

  // Fills the joint of that Skeleton name (beckon/skeleton.hpp names: "left_shoulder",
  // "right_hand", "neck", "hip_center", ...); false for a joint this file does not use.
  bool set(std::string_view joint_name, const Joint& joint);
};

enum class Side { left, right };
const char* to_string(Side side);  // "left", "right"
std::optional<Side> parse_side(std::string_view text);  // "left" / "right"; nullopt otherwise

// Which vector gives the ground-plane angle (seed 000: shoulder-hand worked better).
enum class AngleVector { shoulder_hand, elbow_hand };
const char* to_string(AngleVector vector);  // "shoulder-hand", "elbow-hand"
// "shoulder-hand" / "elbow-hand"; nullopt for anything else.
std::optional<AngleVector> parse_angle_vector(std::string_view text);

// Where a hand is relative to the body (seed 004): above the neck, between neck and hips, below
// the hips, or unknown when a joint needed is missing, below min_confidence or not finite.
enum class Zone { unknown, above_neck, neck_to_hips, below_hips };
const char* to_string(Zone zone);  // "unknown", "above_neck", "neck_to_hips", "below_hips"
std::optional<Zone> parse_zone(std::string_view text);  // the names to_string gives

struct Options {
  double min_confidence = 0.5;  // joints below it count as missing
  double min_extension = 0.9;   // |shoulder->wrist| / (|shoulder->elbow| + |elbow->wrist|)
  double min_raise_deg = 30;    // shoulder->hand at least this far from straight down and up
  double steady_angle_deg = 5;  // the ray stays this close to where the hold began ...
  double hold_time_s = 0.5;     // ... for this long (frame time) before the pointing counts
  AngleVector vector = AngleVector::shoulder_hand;
  // Frames further apart than this (the body was lost for a while) start a new hold.
  double max_gap_s = 0.5;
};

// std::invalid_argument naming the first option out of its range.
void validate(const Options& options);

// One arm in one frame, measured without any history.
struct ArmPose {
  bool tracked = false;   // shoulder, elbow, wrist and hand (or the wrist in its place) usable
  bool pointing = false;  // tracked, extended (min_extension) and raised (min_raise_deg)
  double angle = 0;       // rad on the ground plane, negative = left (0 when undefined)
  Vec3 origin;            // the shoulder, m
  Vec3 ray;               // unit: least-squares line through shoulder, elbow, wrist
  double extension = 0;   // 0..1, 1 = straight arm
  double raise = 0;       // rad between shoulder->hand and straight down (0 hanging, pi up)
  double joint_confidence = 0;  // min of shoulder, elbow and wrist confidence
};

// The hand joint when usable, else the wrist (ROS4HRI skeletons have no hand joint).
const Joint& hand_or_wrist(const Arm& arm, double min_confidence);

// Geometry of one arm (tracked = false, and nothing else filled, when a joint is unusable or the
// arm has no length).
ArmPose measure_arm(const Arm& arm, const Options& options);

// The least-squares line through three points (principal axis of their scatter), unit length and
// oriented from a towards c; nullopt when the points coincide.
std::optional<Vec3> fit_ray(const Vec3& a, const Vec3& b, const Vec3& c);

// Ground-plane angle of v (rad, from +x, negative = left); nullopt when v is (nearly) vertical
// or not finite.
std::optional<double> ground_angle(const Vec3& v);

// Zone of hand: hips = hip_center, else the mean of left and right hip (both needed).
Zone hand_zone(const Joint& hand, const Body& body, double min_confidence);

// Everything one frame says, without history.
struct FrameAnalysis {
  ArmPose left, right;
  Zone left_zone = Zone::unknown, right_zone = Zone::unknown;
  std::optional<Side> pointing_arm;  // the pointing arm; both: the more extended one
  const ArmPose& arm(Side side) const { return side == Side::left ? left : right; }
};
FrameAnalysis analyse(const Body& body, const Options& options);

// A pointing held steady for hold_time: the means over the hold.
struct Pointing {
  Side side = Side::right;
  double angle = 0;  // rad, ground plane, negative = left
  Vec3 origin;       // mean shoulder position, m
  Vec3 ray;          // unit, mean ray direction
  // confidence = joint_confidence x straightness x steadiness, each 0..1:
  double confidence = 0;
  double joint_confidence = 0;  // mean over the hold of min(shoulder, elbow, wrist confidence)
  double straightness = 0;      // mean extension over the hold
  double steadiness = 0;        // 1 - spread / steady_angle, clamped to 0..1
  double held_s = 0;            // time from the hold's first frame to this one
  std::int64_t time_ns = 0;     // time of the frame that completed the hold
};

struct Update {
  FrameAnalysis frame;
  std::optional<Pointing> pointing;  // set once per hold, on the frame that completes it
  bool zones_changed = false;        // the first frame, or a hand changed zone
};

// The state of one body across frames. A hold starts on a frame where an arm points; it goes on
// while that arm keeps pointing within steady_angle of the hold's first ray, with frames no more
// than max_gap_s apart and in time order; it is reported once, on the first frame at least
// hold_time after its start. Anything else (the arm drops, the other arm takes over, the ray
// moves beyond the tolerance) ends it, and a moved ray starts the next hold from there.
class Tracker {
 public:
  explicit Tracker(const Options& options = {});  // validate()s them
  Update update(const Body& body);
  void reset();  // forget the hold and the zones (the body was lost)
  const Options& options() const { return options_; }

 private:
  struct Hold {
    bool active = false;
    bool reported = false;
    Side side = Side::right;
    Vec3 first_ray;
    std::int64_t start_ns = 0;
    int frames = 0;
    Vec3 ray_sum, origin_sum;
    double ground_x_sum = 0, ground_y_sum = 0;  // unit ground-plane vectors
    double confidence_sum = 0, extension_sum = 0;
  };
  void start_hold(Side side, const ArmPose& arm, std::int64_t t);
  void add_to_hold(const ArmPose& arm);
  Pointing summarise(std::int64_t t) const;

  Options options_;
  double cos_steady_ = 1;
  std::int64_t hold_ns_ = 0;
  std::int64_t max_gap_ns_ = 0;
  Hold hold_;
  bool have_last_ = false;
  std::int64_t last_ns_ = 0;
  Zone last_left_ = Zone::unknown, last_right_ = Zone::unknown;
  bool have_zones_ = false;
};

}  // namespace beckon::pointing
