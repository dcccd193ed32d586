// The person, the scene and the body geometry of beckon::handsynth.
#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "internal.hpp"

namespace beckon::handsynth {

namespace {

constexpr std::array<const char*, 7> kPoseNames{"closed", "one",       "victory", "three",
                                                "five",   "thumbs_up", "pointing"};

}  // namespace

const char* to_string(Pose pose) { return kPoseNames[static_cast<std::size_t>(pose)]; }

std::optional<Pose> parse_pose(std::string_view text) {
  for (std::size_t i = 0; i < kPoseNames.size(); ++i) {
    if (text == kPoseNames[i]) return static_cast<Pose>(i);
  }
  return std::nullopt;
}

const std::vector<Pose>& all_poses() {
  static const std::vector<Pose> poses{Pose::closed, Pose::one,       Pose::victory, Pose::three,
                                       Pose::five,   Pose::thumbs_up, Pose::pointing};
  return poses;
}

using detail::normal;
using detail::uniform;

Person random_person(std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x68616e6473796e74ULL);  // "handsynt"
  Person p;
  p.seed = seed;
  // Height and hand length correlate (hand ~ 0.108 of height), each with its own spread.
  const double build = uniform(rng, 0.0, 1.0);
  p.height_m = std::clamp(1.50 + 0.45 * build + normal(rng, 0, 0.04), 1.50, 1.95);
  p.hand_length_m = std::clamp(0.16 + 0.05 * (0.6 * build + 0.4 * uniform(rng, 0, 1)), 0.16, 0.21);
  const double L = p.hand_length_m;
  p.palm_length_m = L * uniform(rng, 0.53, 0.57);
  p.palm_width_m = L * uniform(rng, 0.42, 0.50);
  p.palm_thickness_m = std::clamp(L * uniform(rng, 0.13, 0.165), 0.022, 0.034);
  // Finger lengths, knuckle to tip: the middle finger makes up the hand length.
  const double middle = L - p.palm_length_m + 0.004;
  p.finger_length_m[2] = middle;
  p.finger_length_m[1] = middle * uniform(rng, 0.88, 0.95);
  p.finger_length_m[3] = middle * uniform(rng, 0.90, 0.97);
  p.finger_length_m[4] = middle * uniform(rng, 0.72, 0.80);
  p.finger_length_m[0] = L * uniform(rng, 0.50, 0.57);  // thumb, metacarpal included
  for (std::size_t f = 1; f < kFingers; ++f) {
    const double prox = uniform(rng, 0.43, 0.48), mid = uniform(rng, 0.28, 0.32);
    p.segment_share[f] = {prox, mid, 1.0 - prox - mid};
  }
  {
    const double meta = uniform(rng, 0.38, 0.43), prox = uniform(rng, 0.31, 0.35);
    p.segment_share[0] = {meta, prox, 1.0 - meta - prox};
  }
  // Thickness: radius ~ 0.047 L for the middle finger, varied per person.
  const double thick = L * 0.047 * uniform(rng, 0.88, 1.12);
  p.finger_radius_m = {thick * uniform(rng, 1.12, 1.25), thick * uniform(rng, 0.95, 1.0), thick,
                       thick * uniform(rng, 0.90, 0.96), thick * uniform(rng, 0.78, 0.86)};
  p.thumb_base_along = uniform(rng, 0.06, 0.18);
  p.thumb_base_out = uniform(rng, 0.34, 0.42);
  p.thumb_rest_abduction_deg = uniform(rng, 30, 48);
  const double bulk = uniform(rng, 0.0, 1.0);  // slim .. heavy
  p.wrist_radius_m = 0.023 + 0.009 * (0.5 * bulk + 0.5 * uniform(rng, 0, 1));
  p.elbow_radius_m = std::max(p.wrist_radius_m + 0.008, 0.035 + 0.015 * bulk);
  p.upper_arm_radius_m = p.elbow_radius_m * uniform(rng, 1.0, 1.15);
  p.upper_arm_length_m = p.height_m * uniform(rng, 0.178, 0.194);
  p.forearm_length_m = p.height_m * uniform(rng, 0.138, 0.152);
  p.shoulder_width_m = p.height_m * uniform(rng, 0.215, 0.245);
  p.torso_width_m = std::clamp(0.30 + 0.14 * (0.6 * bulk + 0.4 * uniform(rng, 0, 1)), 0.30, 0.44);
  p.torso_depth_m = std::clamp(0.17 + 0.13 * (0.7 * bulk + 0.3 * uniform(rng, 0, 1)), 0.17, 0.30);
  p.head_radius_m = uniform(rng, 0.085, 0.102);
  for (PoseStyle& s : p.style) {
    s.curl = uniform(rng, 0.80, 1.08);
    s.spread = uniform(rng, 0.6, 1.4);
    s.straight_bend_deg = uniform(rng, 0, 14);
    s.thumb_abduction_deg = uniform(rng, -10, 10);
    s.thumb_flex_deg = uniform(rng, -10, 10);
    for (double& o : s.finger_offset_deg) o = uniform(rng, -6, 6);
    s.wrist_roll_deg = uniform(rng, -12, 12);
    s.wrist_pitch_deg = uniform(rng, -12, 12);
    s.wrist_yaw_deg = uniform(rng, -12, 12);
  }
  return p;
}

namespace detail {
void scene_hand_axes(const Scene& scene, V3& d, V3& n, V3& r);
}  // namespace detail

Scene random_scene(const Person& person, Pose pose, pointing::Side hand, std::mt19937_64& rng) {
  using detail::V3;
  Scene s;
  s.person = person;
  s.pose = pose;
  s.hand = hand;
  const double H = person.height_m;
  s.distance_m = uniform(rng, 1.15, 3.0);
  s.body_yaw_deg = uniform(rng, -20, 20);
  switch (pose) {
    case Pose::thumbs_up:
      s.wrist_roll_deg = uniform(rng, -20, 20);
      s.wrist_pitch_deg = uniform(rng, -15, 15);
      s.wrist_yaw_deg = uniform(rng, -15, 20);
      break;
    case Pose::pointing:
      s.wrist_roll_deg = uniform(rng, 0, 60);     // palm down .. palm inwards
      s.wrist_pitch_deg = uniform(rng, -15, 20);  // + = down
      s.wrist_yaw_deg = uniform(rng, -45, 25);    // - = outwards, + = across the body
      break;
    default:
      s.wrist_roll_deg = uniform(rng, -25, 25);
      s.wrist_pitch_deg = uniform(rng, -20, 25);
      s.wrist_yaw_deg = uniform(rng, -15, 25);
      break;
  }
  for (std::size_t f = 0; f < kFingers; ++f) {
    s.jitter.abduction_deg[f] = normal(rng, 0, 3);
    for (double& j : s.jitter.flex_deg[f]) j = normal(rng, 0, 4);
  }
  // The arm by its joint angles (shoulder flexion and abduction, the forearm's elevation and
  // azimuth), kept when the hand lands 20 .. 45 cm in front of the torso between the hips and a
  // little above the head: the elbow then sits where that hand's elbow would.
  V3 d, n, r;
  detail::scene_hand_axes(s, d, n, r);
  const bool raised = pose != Pose::thumbs_up && pose != Pose::pointing;
  const double sw = 0.5 * person.shoulder_width_m;
  const V3 shoulder{0, sw, 0.80 * H - 0.04};
  const double max_forward = std::min(0.45, s.distance_m - 0.95);
  V3 palm{0.5 * person.torso_depth_m + 0.3, sw, 0.8 * H};
  for (int attempt = 0; attempt < 400; ++attempt) {
    const double flex = uniform(rng, 10, 125) * detail::kDeg;
    const double abd = uniform(rng, 0, 30) * detail::kDeg;
    const double elev = (raised ? uniform(rng, 25, 88) : uniform(rng, -15, 40)) * detail::kDeg;
    const double azim = uniform(rng, -15, 40) * detail::kDeg;  // + = towards the midline
    const V3 upper = detail::normalised({std::sin(flex), std::sin(abd), -std::cos(flex)});
    const V3 fore{std::cos(elev) * std::cos(azim), -std::cos(elev) * std::sin(azim),
                  std::sin(elev)};
    const V3 elbow = shoulder + person.upper_arm_length_m * upper;
    const V3 wrist = elbow + person.forearm_length_m * fore;
    const V3 p = wrist + (0.5 * person.palm_length_m + 0.012) * d;
    const double forward = p.x - 0.5 * person.torso_depth_m;
    const bool ok = forward >= 0.20 && forward <= max_forward && p.z >= 0.50 * H &&
                    p.z <= 1.03 * H && p.y - sw >= -0.15 && p.y - sw <= 0.25 &&
                    detail::dot(fore, d) >= std::cos(75 * detail::kDeg);
    palm = p;
    if (ok) break;
  }
  s.hand_forward_m = std::clamp(palm.x - 0.5 * person.torso_depth_m, 0.20, max_forward);
  s.hand_outward_m = palm.y - sw;
  const double hand_depth = s.distance_m - s.hand_forward_m;
  // Where the sensor is: the hand inside the field of view.
  const double v_limit = std::clamp(0.457 * hand_depth - 0.14, 0.0, 0.7);
  s.hand_height_m = uniform(rng, -v_limit, v_limit);
  s.sensor_height_m = palm.z - s.hand_height_m;
  if (s.sensor_height_m < 0.3 || s.sensor_height_m > 2.2) {
    s.sensor_height_m = std::clamp(s.sensor_height_m, 0.3, 2.2);
    s.hand_height_m = palm.z - s.sensor_height_m;
  }
  const double h_limit = std::max(0.0, 0.61 * hand_depth - 0.16);
  const double hand_y = uniform(rng, -h_limit, h_limit);
  const double side = hand == pointing::Side::right ? 1.0 : -1.0;  // the hand's side is +y/-y
  const double yaw = s.body_yaw_deg * detail::kDeg;
  s.lateral_m =
      std::clamp(hand_y + palm.x * std::sin(yaw) - side * palm.y * std::cos(yaw), -1.2, 1.2);
  s.wall_gap_m = uniform(rng, 0.8, 2.5);
  s.wall_yaw_deg = uniform(rng, -25, 25);
  return s;
}

namespace detail {

namespace {

// Coordinates while building: f ahead of the person (towards the sensor), l towards the
// commanding hand's side, u up from the floor; mapped to the sensor frame at the end (a mirror for
// one of the hands, so a left hand is exactly a mirrored right hand).
struct Mapper {
  V3 origin, f, l, u;
  V3 point(V3 p) const { return origin + p.x * f + p.y * l + p.z * u; }
  V3 vec(V3 p) const { return p.x * f + p.y * l + p.z * u; }
};

struct Builder {
  std::vector<Primitive> out;

  void sphere(V3 c, double r, Label label) {
    Primitive p;
    p.shape = Shape::sphere;
    p.label = label;
    p.a = c;
    p.r = r;
    out.push_back(p);
  }
  void capsule(V3 a, V3 b, double r, Label label) {
    Primitive p;
    p.shape = Shape::capsule;
    p.label = label;
    p.a = a;
    p.b = b;
    p.r = r;
    out.push_back(p);
  }
  // A tapered limb as a chain of capsules whose radii step from ra to rb.
  void tapered(V3 a, V3 b, double ra, double rb, int pieces, Label label) {
    for (int i = 0; i < pieces; ++i) {
      const double t0 = static_cast<double>(i) / pieces, t1 = static_cast<double>(i + 1) / pieces;
      const double r = ra + (rb - ra) * (i + 0.5) / pieces;
      capsule(a + t0 * (b - a), a + t1 * (b - a), r, label);
    }
  }
  void oriented(Shape shape, V3 c, V3 e0, V3 e1, V3 e2, double h0, double h1, double h2,
                Label label) {
    Primitive p;
    p.shape = shape;
    p.label = label;
    p.a = c;
    p.e[0] = e0;
    p.e[1] = e1;
    p.e[2] = e2;
    p.h[0] = h0;
    p.h[1] = h1;
    p.h[2] = h2;
    out.push_back(p);
  }
};

// The hand's frame: d distal (wrist to knuckles), n out of the palm, r towards the thumb.
struct HandFrame {
  V3 c, d, n, r;
  V3 at(double ad, double an, double ar) const { return c + ad * d + an * n + ar * r; }
};

// Rotate (x, y) by angle in their plane: x -> x cos + y sin, y -> y cos - x sin.
void turn(V3& x, V3& y, double angle) {
  const V3 nx = towards(x, y, angle);
  const V3 ny = std::cos(angle) * y - std::sin(angle) * x;
  x = nx;
  y = ny;
}

// The commanding hand's axes in building coordinates (see Mapper): d distal, n out of the palm, r
// towards the thumb. The pose's base orientation, then the wrist angles and the person's habit.
void hand_axes(const Scene& scene, V3& d, V3& n, V3& r) {
  const PoseStyle& st = scene.person.style_of(scene.pose);
  switch (scene.pose) {
    case Pose::thumbs_up:  // fist sideways: knuckles to the sensor, palm to the midline
      d = {1, 0, 0};
      n = {0, -1, 0};
      break;
    case Pose::pointing:  // forwards, palm down
      d = {1, 0, 0};
      n = {0, 0, -1};
      break;
    default:  // palm to the sensor, fingers up
      d = {0, 0, 1};
      n = {1, 0, 0};
      break;
  }
  // In (f, l, u) coordinates the right-hand rule of a right hand reads r = -(d x n).
  r = -cross(d, n);
  turn(d, r, (scene.wrist_yaw_deg + st.wrist_yaw_deg) * kDeg);
  turn(d, n, (scene.wrist_pitch_deg + st.wrist_pitch_deg) * kDeg);
  turn(n, r, (scene.wrist_roll_deg + st.wrist_roll_deg) * kDeg);
}

struct FingerAngles {
  double abduction_deg = 0;          // towards the thumb side
  std::array<double, 3> flex_deg{};  // MCP, PIP, DIP (thumb: -, MCP, IP)
};
struct ThumbAngles {
  double abduction_deg = 45;   // in the palm plane, from the fingers' direction towards r
  double palmar_deg = 15;      // out of the palm plane towards n
  double opposition_deg = 15;  // turns its flexion from across the palm (0) to into the palm (90)
  double mcp_deg = 5, ip_deg = 5;
};

// Nominal joint angles of a pose with the person's style and the capture's jitter.
void pose_angles(const Scene& scene, std::array<FingerAngles, kFingers>& fingers,
                 ThumbAngles& thumb) {
  const Person& p = scene.person;
  const PoseStyle& st = p.style_of(scene.pose);
  std::array<bool, kFingers> extended{};
  std::array<double, kFingers> spread{};  // nominal abduction of extended fingers
  switch (scene.pose) {
    case Pose::closed:
    case Pose::thumbs_up:
      break;
    case Pose::one:
    case Pose::pointing:
      extended[1] = true;
      spread[1] = 2;
      break;
    case Pose::victory:
      extended[1] = extended[2] = true;
      spread[1] = 10;
      spread[2] = -10;
      break;
    case Pose::three:
      extended[1] = extended[2] = extended[3] = true;
      spread[1] = 8;
      spread[2] = 0;
      spread[3] = -8;
      break;
    case Pose::five:
      extended = {true, true, true, true, true};
      spread[1] = 10;
      spread[2] = 1;
      spread[3] = -9;
      spread[4] = -19;
      break;
  }
  // Curled fingers converge a little towards the middle finger.
  constexpr std::array<double, kFingers> kCurledAbduction{0, -3, 0, 3, 7};
  constexpr std::array<double, kFingers> kCurlBoost{0, 0, 0, 4, 8};
  for (std::size_t f = 1; f < kFingers; ++f) {
    FingerAngles& a = fingers[f];
    const double off = st.finger_offset_deg[f];
    if (extended[f]) {
      a.abduction_deg = spread[f] * st.spread;
      a.flex_deg = {0.6 * st.straight_bend_deg + 0.5 * off, st.straight_bend_deg + 0.5 * off,
                    0.5 * st.straight_bend_deg};
    } else {
      a.abduction_deg = kCurledAbduction[f];
      a.flex_deg = {(85 + kCurlBoost[f]) * st.curl + off, 100 * st.curl + off,
                    60 * st.curl + 0.5 * off};
    }
    a.abduction_deg += scene.jitter.abduction_deg[f];
    for (std::size_t j = 0; j < 3; ++j) a.flex_deg[j] += scene.jitter.flex_deg[f][j];
    a.flex_deg[0] = std::clamp(a.flex_deg[0], -15.0, 100.0);
    a.flex_deg[1] = std::clamp(a.flex_deg[1], -5.0, 115.0);
    a.flex_deg[2] = std::clamp(a.flex_deg[2], -10.0, 85.0);
  }
  switch (scene.pose) {
    case Pose::five:
      thumb = {p.thumb_rest_abduction_deg, 15, 15, 8, 8};
      break;
    case Pose::thumbs_up:
      thumb = {78, 5, 0, -3, -8};
      break;
    case Pose::three:  // opposed, its tip on the little finger's middle phalanx
      thumb = {-20, 42, -20, 68, 25};
      break;
    case Pose::victory:  // across the ring finger
      thumb = {10, 37, 5, 55, 35};
      break;
    case Pose::closed:
    case Pose::one:
    case Pose::pointing:  // across the middle phalanges of index and middle
      thumb = {12, 37, 5, 46, 32};
      break;
  }
  thumb.abduction_deg += st.thumb_abduction_deg + scene.jitter.abduction_deg[0];
  thumb.palmar_deg += 0.5 * st.thumb_abduction_deg;
  thumb.mcp_deg += st.thumb_flex_deg + scene.jitter.flex_deg[0][1];
  thumb.ip_deg += st.thumb_flex_deg + scene.jitter.flex_deg[0][2];
  thumb.opposition_deg += scene.jitter.flex_deg[0][0];
}

// The hand: palm slab, thenar and hypothenar pads, fingers, thumb, wrist.
void build_hand(const Scene& scene, const HandFrame& h, Builder& b) {
  const Person& p = scene.person;
  const double Lp = p.palm_length_m, W = p.palm_width_m, T = p.palm_thickness_m;
  const double rt = 0.5 * T;
  // Palm: a rectangle swept by a sphere of radius T/2 (a box and four edge capsules).
  const double hd = 0.5 * Lp - rt, hr = 0.5 * W - rt;
  b.oriented(Shape::box, h.c, h.d, h.r, h.n, hd, hr, rt, Label::hand);
  const V3 c00 = h.at(-hd, 0, -hr), c01 = h.at(-hd, 0, hr), c10 = h.at(hd, 0, -hr),
           c11 = h.at(hd, 0, hr);
  b.capsule(c00, c01, rt, Label::hand);
  b.capsule(c10, c11, rt, Label::hand);
  b.capsule(c00, c10, rt, Label::hand);
  b.capsule(c01, c11, rt, Label::hand);
  // Thenar (thumb side) and hypothenar pads bulge out of the palm, near the wrist.
  b.oriented(Shape::ellipsoid, h.at(-0.17 * Lp, 0.22 * T, 0.24 * W), h.d, h.r, h.n, 0.30 * Lp,
             0.22 * W, 0.55 * T, Label::hand);
  b.oriented(Shape::ellipsoid, h.at(-0.12 * Lp, 0.12 * T, -0.30 * W), h.d, h.r, h.n, 0.32 * Lp,
             0.16 * W, 0.5 * T, Label::hand);
  // Wrist: an ellipsoid joining the palm to the forearm.
  b.oriented(Shape::ellipsoid, h.at(-0.5 * Lp - 0.005, -0.05 * T, 0.02 * W), h.d, h.r, h.n, 0.035,
             0.40 * W, 0.9 * p.wrist_radius_m, Label::hand);

  std::array<FingerAngles, kFingers> angles{};
  ThumbAngles thumb;
  pose_angles(scene, angles, thumb);
  const double scale = p.hand_length_m / 0.19;
  constexpr std::array<double, kFingers> kAcross{0, 0.36, 0.12, -0.12, -0.355};
  constexpr std::array<double, kFingers> kBack{0, 0.004, 0.0, 0.006, 0.019};
  for (std::size_t f = 1; f < kFingers; ++f) {
    const double r0 = p.finger_radius_m[f];
    const std::array<double, 3> radius{r0, 0.92 * r0, 0.84 * r0};
    V3 joint = h.at(0.5 * Lp - 0.6 * r0 - kBack[f] * scale, -0.1 * T, kAcross[f] * W);
    V3 dir = h.d, side = h.r, palmar = h.n;
    turn(dir, side, angles[f].abduction_deg * kDeg);
    const double length = p.finger_length_m[f] - radius[2];
    for (std::size_t s = 0; s < 3; ++s) {
      turn(dir, palmar, angles[f].flex_deg[s] * kDeg);
      const V3 next = joint + length * p.segment_share[f][s] * dir;
      b.capsule(joint, next, radius[s], Label::hand);
      joint = next;
    }
  }
  // Thumb: from its carpometacarpal joint near the wrist on the radial side.
  {
    const double r0 = p.finger_radius_m[0];
    const std::array<double, 3> radius{1.15 * r0, r0, 0.9 * r0};
    V3 joint = h.at(-0.5 * Lp + p.thumb_base_along * Lp, 0.1 * T, p.thumb_base_out * W);
    const double a = thumb.abduction_deg * kDeg, pl = thumb.palmar_deg * kDeg;
    V3 dir = normalised(std::cos(pl) * towards(h.d, h.r, a) + std::sin(pl) * h.n);
    const double om = thumb.opposition_deg * kDeg;
    const V3 raw = std::cos(om) * (-h.r) + std::sin(om) * h.n;
    V3 flex = normalised(raw - dot(raw, dir) * dir);
    const double length = p.finger_length_m[0] - radius[2];
    const std::array<double, 3> bend{0, thumb.mcp_deg, thumb.ip_deg};
    for (std::size_t s = 0; s < 3; ++s) {
      turn(dir, flex, bend[s] * kDeg);
      const V3 next = joint + length * p.segment_share[0][s] * dir;
      b.capsule(joint, next, radius[s], Label::hand);
      joint = next;
    }
  }
}

}  // namespace

void scene_hand_axes(const Scene& scene, V3& d, V3& n, V3& r) { hand_axes(scene, d, n, r); }

Body build_body(const Scene& scene) {
  const Person& p = scene.person;
  const double H = p.height_m;
  const double yaw = scene.body_yaw_deg * kDeg;
  const double side = scene.hand == pointing::Side::right ? 1.0 : -1.0;
  Mapper m;
  m.f = {-std::cos(yaw), -std::sin(yaw), 0};
  // The person's right, seen from the sensor, is +y when facing it; the commanding side is l.
  m.l = side * V3{-std::sin(yaw), std::cos(yaw), 0};
  m.u = {0, 0, 1};
  m.origin = {scene.distance_m + 0.5 * p.torso_depth_m * std::cos(yaw), scene.lateral_m,
              -scene.sensor_height_m};

  Builder b;
  const double D = p.torso_depth_m, Wt = p.torso_width_m;
  const double hip_u = 0.53 * H, torso_bottom = 0.49 * H, shoulder_u = 0.80 * H;
  const double sw = 0.5 * p.shoulder_width_m;
  // Torso: a box with rounded sides (vertical capsules), shoulders, neck, head, legs.
  {
    const double half_w = std::max(0.02, 0.5 * Wt - 0.5 * D);
    const double top = shoulder_u - 0.02;
    const V3 centre{0, 0, 0.5 * (torso_bottom + top)};
    b.oriented(Shape::box, m.point(centre), m.vec({1, 0, 0}), m.vec({0, 1, 0}), m.vec({0, 0, 1}),
               0.5 * D, half_w, 0.5 * (top - torso_bottom), Label::body);
    for (double s : {-1.0, 1.0}) {
      b.capsule(m.point({0, s * half_w, torso_bottom + 0.5 * D}),
                m.point({0, s * half_w, top - 0.3 * D}), 0.5 * D, Label::body);
    }
    b.capsule(m.point({-0.01, -(sw - 0.03), shoulder_u - 0.04}),
              m.point({-0.01, sw - 0.03, shoulder_u - 0.04}), 0.055, Label::body);
    b.capsule(m.point({-0.01, 0, shoulder_u - 0.02}), m.point({-0.01, 0, 0.88 * H}), 0.055,
              Label::body);
    const double hs = p.head_radius_m / 0.095;
    b.oriented(Shape::ellipsoid, m.point({0.0, 0, 0.93 * H}), m.vec({1, 0, 0}), m.vec({0, 1, 0}),
               m.vec({0, 0, 1}), 0.10 * hs, 0.08 * hs, 0.115 * hs, Label::body);
    for (double s : {-1.0, 1.0}) {
      const double leg_r = 0.3 * Wt;
      b.tapered(m.point({0, s * 0.26 * Wt, torso_bottom + 0.03}),
                m.point({0.01, s * 0.27 * Wt, 0.28 * H}), leg_r, 0.7 * leg_r, 2, Label::body);
      b.tapered(m.point({0.01, s * 0.27 * Wt, 0.28 * H}), m.point({0.0, s * 0.28 * Wt, 0.05}),
                0.7 * leg_r, 0.45 * leg_r, 2, Label::body);
    }
  }
  // The other arm hangs by the side.
  const double shoulder_joint_u = shoulder_u - 0.04;
  {
    const V3 s{0, -sw, shoulder_joint_u};
    const V3 e{0.02, -(sw + 0.03), shoulder_joint_u - p.upper_arm_length_m};
    const V3 w{0.12, -(sw + 0.02),
               shoulder_joint_u - p.upper_arm_length_m - 0.93 * p.forearm_length_m};
    b.sphere(m.point(s), 1.1 * p.upper_arm_radius_m, Label::body);
    b.tapered(m.point(s), m.point(e), p.upper_arm_radius_m, p.elbow_radius_m, 2, Label::body);
    b.tapered(m.point(e), m.point(w), p.elbow_radius_m, p.wrist_radius_m, 3, Label::body);
    const V3 e0 = normalised(w - e);
    const V3 e1 = normalised(V3{0, 1, 0} - e0.y * e0);
    const V3 hand_c = w + 0.55 * p.palm_length_m * e0;
    b.oriented(Shape::ellipsoid, m.point(hand_c), m.vec(e0), m.vec(e1), m.vec(cross(e0, e1)),
               0.5 * p.hand_length_m, 0.5 * p.palm_thickness_m, 0.5 * p.palm_width_m, Label::body);
  }

  // The commanding hand: base orientation of the pose, then the wrist angles.
  V3 d, n, r;
  hand_axes(scene, d, n, r);

  V3 palm{0.5 * D + scene.hand_forward_m, sw + scene.hand_outward_m,
          scene.sensor_height_m + scene.hand_height_m};
  const V3 shoulder{0, sw, shoulder_joint_u};
  V3 wrist = palm - (0.5 * p.palm_length_m + 0.012) * d;
  // Two-bone IK, the elbow down, out and back.
  const double ua = p.upper_arm_length_m, fa = p.forearm_length_m;
  V3 sw_vec = wrist - shoulder;
  double reach = norm(sw_vec);
  const double max_reach = 0.985 * (ua + fa), min_reach = std::abs(ua - fa) + 0.05;
  if (reach > max_reach || reach < min_reach) {
    const double want = std::clamp(reach, min_reach, max_reach);
    const V3 shift = (want / std::max(reach, 1e-9) - 1.0) * sw_vec;
    wrist = wrist + shift;
    palm = palm + shift;
    sw_vec = wrist - shoulder;
    reach = norm(sw_vec);
  }
  const V3 axis = (1.0 / reach) * sw_vec;
  V3 pole{-0.3, 0.6, -1.0};
  pole = normalised(pole - dot(pole, axis) * axis);
  const double cos_a =
      std::clamp((ua * ua + reach * reach - fa * fa) / (2 * ua * reach), -1.0, 1.0);
  const V3 elbow = shoulder + ua * (cos_a * axis + std::sqrt(1 - cos_a * cos_a) * pole);

  b.sphere(m.point(shoulder), 1.1 * p.upper_arm_radius_m, Label::arm);
  b.tapered(m.point(shoulder), m.point(elbow), p.upper_arm_radius_m, p.elbow_radius_m, 2,
            Label::arm);
  b.tapered(m.point(elbow), m.point(wrist - 0.02 * normalised(wrist - elbow)), p.elbow_radius_m,
            p.wrist_radius_m, 4, Label::arm);

  HandFrame hf{m.point(palm), m.vec(d), m.vec(n), m.vec(r)};
  build_hand(scene, hf, b);

  Body body;
  body.primitives = std::move(b.out);
  body.palm_centre = m.point(palm);
  body.wrist = m.point(wrist);
  body.elbow = m.point(elbow);
  body.shoulder = m.point(shoulder);
  body.neck = m.point({0, 0, 0.84 * H});
  body.head = m.point({0, 0, 0.93 * H});
  body.hip_center = m.point({0, 0, hip_u});
  body.hand_distal = m.vec(d);
  if (scene.wall_gap_m > 0) {
    const double wy = scene.wall_yaw_deg * kDeg;
    body.has_wall = true;
    body.wall_normal = {-std::cos(wy), -std::sin(wy), 0};
    const V3 on_wall{scene.distance_m + scene.wall_gap_m, scene.lateral_m, 0};
    body.wall_offset = dot(body.wall_normal, on_wall);
  }
  return body;
}

}  // namespace detail
}  // namespace beckon::handsynth
