#include "beckon/pointing/pointing.hpp"

#include "beckon/pointing/vector_ops.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace beckon::pointing {
namespace {

// Shorter than this (m) is no segment: coincident joints, a tracker's placeholder.
constexpr double kMinLength = 1e-3;

// Largest eigenvalue's eigenvector of the symmetric 3x3 matrix [a00 a01 a02; . a11 a12; . . a22]
// (closed form: the trigonometric solution of the characteristic cubic, then the cross product of
// two rows of A - lambda I, which is orthogonal to both and so spans their null space). nullopt
// when the largest eigenvalue is not single (no unique axis).
std::optional<Vec3> principal_axis(double a00, double a01, double a02, double a11, double a12,
                                   double a22) {
  const double off = a01 * a01 + a02 * a02 + a12 * a12;
  const double q = (a00 + a11 + a22) / 3.0;
  const double p2 =
      (a00 - q) * (a00 - q) + (a11 - q) * (a11 - q) + (a22 - q) * (a22 - q) + 2.0 * off;
  if (!(p2 > 0)) return std::nullopt;  // a multiple of the identity: every direction is an axis
  const double p = std::sqrt(p2 / 6.0);
  const double b00 = (a00 - q) / p, b11 = (a11 - q) / p, b22 = (a22 - q) / p;
  const double b01 = a01 / p, b02 = a02 / p, b12 = a12 / p;
  const double det_b =
      b00 * (b11 * b22 - b12 * b12) - b01 * (b01 * b22 - b12 * b02) + b02 * (b01 * b12 - b11 * b02);
  const double r = std::clamp(det_b / 2.0, -1.0, 1.0);
  const double lambda = q + 2.0 * p * std::cos(std::acos(r) / 3.0);
  const Vec3 row0{a00 - lambda, a01, a02};
  const Vec3 row1{a01, a11 - lambda, a12};
  const Vec3 row2{a02, a12, a22 - lambda};
  const Vec3 c01 = cross(row0, row1), c02 = cross(row0, row2), c12 = cross(row1, row2);
  const double n01 = dot(c01, c01), n02 = dot(c02, c02), n12 = dot(c12, c12);
  const Vec3& best = n01 >= n02 && n01 >= n12 ? c01 : (n02 >= n12 ? c02 : c12);
  const double n = std::sqrt(std::max({n01, n02, n12}));
  // Rows of rank one (a repeated largest eigenvalue): their cross products all vanish.
  if (!(n > 1e-12 * std::max(1.0, lambda * lambda))) return std::nullopt;
  return best * (1.0 / n);
}

}  // namespace

bool Joint::usable(double min_confidence) const {
  return std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(confidence) &&
         confidence >= min_confidence && confidence > 0;
}

bool Body::set(std::string_view joint_name, const Joint& joint) {
  Joint* slot = nullptr;
  if (joint_name.starts_with("left_") || joint_name.starts_with("right_")) {
    const bool is_left = joint_name.front() == 'l';
    Arm& arm = is_left ? left : right;
    const std::string_view part = joint_name.substr(is_left ? 5 : 6);
    if (part == "shoulder")
      slot = &arm.shoulder;
    else if (part == "elbow")
      slot = &arm.elbow;
    else if (part == "wrist")
      slot = &arm.wrist;
    else if (part == "hand")
      slot = &arm.hand;
    else if (part == "hip")
      slot = is_left ? &left_hip : &right_hip;
  } else if (joint_name == "neck") {
    slot = &neck;
  } else if (joint_name == "hip_center") {
    slot = &hip_center;
  } else if (joint_name == "head") {
    slot = &head;
  }
  if (!slot) return false;
  *slot = joint;
  return true;
}

const char* to_string(Side side) { return side == Side::left ? "left" : "right"; }

const char* to_string(AngleVector vector) {
  return vector == AngleVector::shoulder_hand ? "shoulder-hand" : "elbow-hand";
}

std::optional<AngleVector> parse_angle_vector(std::string_view text) {
  if (text == "shoulder-hand") return AngleVector::shoulder_hand;
  if (text == "elbow-hand") return AngleVector::elbow_hand;
  return std::nullopt;
}

std::optional<Side> parse_side(std::string_view text) {
  if (text == "left") return Side::left;
  if (text == "right") return Side::right;
  return std::nullopt;
}

std::optional<Zone> parse_zone(std::string_view text) {
  for (const Zone zone : {Zone::unknown, Zone::above_neck, Zone::neck_to_hips, Zone::below_hips})
    if (text == to_string(zone)) return zone;
  return std::nullopt;
}

const char* to_string(Zone zone) {
  switch (zone) {
    case Zone::above_neck:
      return "above_neck";
    case Zone::neck_to_hips:
      return "neck_to_hips";
    case Zone::below_hips:
      return "below_hips";
    case Zone::unknown:
      break;
  }
  return "unknown";
}

void validate(const Options& o) {
  const auto check = [](double value, double lo, double hi, const char* name) {
    if (!(value >= lo && value <= hi))
      throw std::invalid_argument(std::string(name) + " = " + std::to_string(value) +
                                  " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  };
  check(o.min_confidence, 0, 1, "min_confidence");
  check(o.min_extension, 0, 1, "min_extension");
  check(o.min_raise_deg, 0, 89, "min_raise_deg");  // 90 would leave no direction to point in
  check(o.steady_angle_deg, 0.01, 90, "steady_angle_deg");
  check(o.hold_time_s, 0, 3600, "hold_time_s");
  check(o.max_gap_s, 1e-6, 3600, "max_gap_s");
}

const Joint& hand_or_wrist(const Arm& arm, double min_confidence) {
  return arm.hand.usable(min_confidence) ? arm.hand : arm.wrist;
}

std::optional<Vec3> fit_ray(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 mean = (a + b + c) * (1.0 / 3.0);
  const Vec3 da = a - mean, db = b - mean, dc = c - mean;
  // Scatter matrix of the three points about their mean; its principal axis is the line that
  // minimises the sum of squared perpendicular distances.
  const auto sum = [&](double Vec3::*i, double Vec3::*j) {
    return da.*i * da.*j + db.*i * db.*j + dc.*i * dc.*j;
  };
  std::optional<Vec3> axis =
      principal_axis(sum(&Vec3::x, &Vec3::x), sum(&Vec3::x, &Vec3::y), sum(&Vec3::x, &Vec3::z),
                     sum(&Vec3::y, &Vec3::y), sum(&Vec3::y, &Vec3::z), sum(&Vec3::z, &Vec3::z));
  if (!axis) return std::nullopt;
  return dot(*axis, c - a) < 0 ? *axis * -1.0 : *axis;
}

std::optional<double> ground_angle(const Vec3& v) {
  const double horizontal = std::hypot(v.x, v.y);
  const double length = norm(v);
  // Within about 0.06 degrees of vertical the ground-plane direction is noise.
  if (!std::isfinite(length) || !(horizontal > 1e-3 * length)) return std::nullopt;
  return -std::atan2(v.y, v.x);
}

ArmPose measure_arm(const Arm& arm, const Options& options) {
  const double min_c = options.min_confidence;
  if (!arm.shoulder.usable(min_c) || !arm.elbow.usable(min_c) || !arm.wrist.usable(min_c))
    return {};
  const Vec3 shoulder = arm.shoulder.position(), elbow = arm.elbow.position(),
             wrist = arm.wrist.position(), hand = hand_or_wrist(arm, min_c).position();
  const double path = norm(elbow - shoulder) + norm(wrist - elbow);
  const Vec3 to_hand = hand - shoulder;
  const double reach_to_hand = norm(to_hand);
  if (!(path > kMinLength) || !(reach_to_hand > kMinLength)) return {};
  const std::optional<Vec3> ray = fit_ray(shoulder, elbow, wrist);
  if (!ray) return {};

  ArmPose pose;
  pose.tracked = true;
  pose.origin = shoulder;
  pose.ray = *ray;
  pose.extension = std::min(1.0, norm(wrist - shoulder) / path);
  pose.raise = std::acos(std::clamp(-to_hand.z / reach_to_hand, -1.0, 1.0));
  pose.joint_confidence =
      std::min({arm.shoulder.confidence, arm.elbow.confidence, arm.wrist.confidence});
  const Vec3 angle_vector = options.vector == AngleVector::shoulder_hand ? to_hand : hand - elbow;
  const std::optional<double> angle = ground_angle(angle_vector);
  pose.angle = angle.value_or(0.0);
  const double min_raise = geometry::radians(options.min_raise_deg);
  // Hanging arms rest; an arm straight up is a raised hand, not a direction on the ground.
  pose.pointing = angle.has_value() && pose.extension >= options.min_extension &&
                  pose.raise >= min_raise && pose.raise <= geometry::kPi - min_raise;
  return pose;
}

Zone hand_zone(const Joint& hand, const Body& body, double min_confidence) {
  if (!hand.usable(min_confidence) || !body.neck.usable(min_confidence)) return Zone::unknown;
  double hips = 0;
  if (body.hip_center.usable(min_confidence))
    hips = body.hip_center.z;
  else if (body.left_hip.usable(min_confidence) && body.right_hip.usable(min_confidence))
    hips = (body.left_hip.z + body.right_hip.z) / 2.0;
  else
    return Zone::unknown;
  if (!(body.neck.z > hips)) return Zone::unknown;  // not an upright body: no zones to speak of
  if (hand.z > body.neck.z) return Zone::above_neck;
  if (hand.z < hips) return Zone::below_hips;
  return Zone::neck_to_hips;  // both boundaries included
}

FrameAnalysis analyse(const Body& body, const Options& options) {
  FrameAnalysis f;
  f.left = measure_arm(body.left, options);
  f.right = measure_arm(body.right, options);
  const double min_c = options.min_confidence;
  f.left_zone = hand_zone(hand_or_wrist(body.left, min_c), body, min_c);
  f.right_zone = hand_zone(hand_or_wrist(body.right, min_c), body, min_c);
  if (f.left.pointing && f.right.pointing)
    f.pointing_arm = f.left.extension > f.right.extension ? Side::left : Side::right;
  else if (f.left.pointing)
    f.pointing_arm = Side::left;
  else if (f.right.pointing)
    f.pointing_arm = Side::right;
  return f;
}

Tracker::Tracker(const Options& options) : options_(options) {
  validate(options_);
  cos_steady_ = std::cos(geometry::radians(options_.steady_angle_deg));
  hold_ns_ = std::llround(options_.hold_time_s * 1e9);
  max_gap_ns_ = std::llround(options_.max_gap_s * 1e9);
}

void Tracker::reset() {
  hold_ = {};
  have_last_ = false;
  have_zones_ = false;
  last_left_ = last_right_ = Zone::unknown;
}

void Tracker::start_hold(Side side, const ArmPose& arm, std::int64_t t) {
  hold_ = {};
  hold_.active = true;
  hold_.side = side;
  hold_.first_ray = arm.ray;
  hold_.start_ns = t;
  add_to_hold(arm);
}

void Tracker::add_to_hold(const ArmPose& arm) {
  ++hold_.frames;
  hold_.ray_sum = hold_.ray_sum + arm.ray;
  hold_.origin_sum = hold_.origin_sum + arm.origin;
  // Angles are averaged as unit vectors, so a hold across ±180 degrees does not average to 0.
  hold_.ground_x_sum += std::cos(arm.angle);
  hold_.ground_y_sum -= std::sin(arm.angle);
  hold_.confidence_sum += arm.joint_confidence;
  hold_.extension_sum += arm.extension;
}

Pointing Tracker::summarise(std::int64_t t) const {
  const double n = hold_.frames;
  const double resultant = norm(hold_.ray_sum);
  Pointing p;
  p.side = hold_.side;
  p.angle = -std::atan2(hold_.ground_y_sum, hold_.ground_x_sum);
  p.origin = hold_.origin_sum * (1.0 / n);
  p.ray = hold_.ray_sum * (1.0 / resultant);  // rays within 90 degrees: never cancels
  // Spread of the rays about their mean: for small angles the mean resultant length R of unit
  // vectors is 1 - sigma^2 / 2 (sigma = rms angle from the mean direction, rad).
  const double spread = std::sqrt(std::max(0.0, 2.0 * (1.0 - resultant / n)));
  p.steadiness = std::clamp(1.0 - spread / geometry::radians(options_.steady_angle_deg), 0.0, 1.0);
  p.joint_confidence = std::clamp(hold_.confidence_sum / n, 0.0, 1.0);
  p.straightness = std::clamp(hold_.extension_sum / n, 0.0, 1.0);
  p.confidence = p.joint_confidence * p.straightness * p.steadiness;
  p.held_s = static_cast<double>(t - hold_.start_ns) * 1e-9;
  p.time_ns = t;
  return p;
}

Update Tracker::update(const Body& body) {
  Update u;
  u.frame = analyse(body, options_);
  const std::int64_t t = body.time_ns;

  u.zones_changed =
      !have_zones_ || u.frame.left_zone != last_left_ || u.frame.right_zone != last_right_;
  have_zones_ = true;
  last_left_ = u.frame.left_zone;
  last_right_ = u.frame.right_zone;

  // Frames out of order (a replayed clip restarting) or after a gap say nothing about the
  // direction in between: the hold cannot go on across them.
  const bool continuous = have_last_ && t >= last_ns_ && t - last_ns_ <= max_gap_ns_;
  have_last_ = true;
  last_ns_ = t;
  if (!continuous) hold_.active = false;

  if (!u.frame.pointing_arm) {
    hold_.active = false;  // the arm dropped: rising again starts a new hold
    return u;
  }
  const Side side = *u.frame.pointing_arm;
  const ArmPose& arm = u.frame.arm(side);
  if (!hold_.active || hold_.side != side || dot(arm.ray, hold_.first_ray) < cos_steady_)
    start_hold(side, arm, t);
  else
    add_to_hold(arm);
  if (!hold_.reported && t - hold_.start_ns >= hold_ns_) {
    u.pointing = summarise(t);
    hold_.reported = true;
  }
  return u;
}

}  // namespace beckon::pointing
