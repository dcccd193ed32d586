// Synthetic Kinect v1 depth clouds of a person showing a static hand pose (seed 004), for training
// and evaluating a hand-pose classifier where no real captures exist. No PCL, no DDS.
//
// The model: an articulated hand (a rounded palm slab with a thenar pad, four fingers of three
// capsule phalanges, a thumb of metacarpal + two phalanges with its own base and opposition), a
// wrist, a tapered forearm and upper arm solved by two-bone IK from the shoulder, a torso, neck,
// head, legs and the other arm hanging down, and a flat wall behind the person. Everything is
// ray cast through a Kinect v1 pinhole camera and degraded as that sensor degrades depth: 1/8 px
// disparity quantisation, disparity noise (sigma_z ~ 1.425e-3 z^2, Khoshelham & Elberink 2012),
// the projector's shadow band on the left of foreground objects, random dropout at depth
// discontinuities and grazing surfaces, a little random dropout elsewhere, millimetre output.
//
// Frame: the skeleton's sensor frame (REP 103): x ahead of the sensor, y to its left, z up, metres.
// Pixel (u, v) with depth d is the point (d, -(u - cx) d / fx, -(v - cy) d / fy).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "beckon/geometry/cloud.hpp"
#include "beckon/pointing/pointing.hpp"

namespace beckon::handsynth {

// closed: a fist, thumb across the middle phalanges of index and middle. one: index up. victory:
// index and middle up, spread as a V. three: index, middle and ring up (thumb holds the little
// finger). five: all five extended and spread. thumbs_up: a fist turned sideways (palm to the
// body's midline, knuckles to the sensor) with the thumb up. pointing: index extended forwards
// towards the sensor or off to a side, palm down / inwards, the other fingers curled.
// closed..five and thumbs_up are held palm (or knuckles) to the sensor, fingers (thumb) up.
enum class Pose { closed, one, victory, three, five, thumbs_up, pointing };
const char* to_string(Pose pose);  // "closed","one","victory","three","five","thumbs_up","pointing"
std::optional<Pose> parse_pose(std::string_view text);  // the names to_string gives; else nullopt
const std::vector<Pose>& all_poses();                   // the 7, in enum order

// Fingers, in this order everywhere.
enum class Finger { thumb, index, middle, ring, little };
inline constexpr std::size_t kFingers = 5;

// How one person holds one pose: the personal style, added to the pose's nominal joint angles.
struct PoseStyle {
  double curl = 1.0;    // flexion of the curled fingers: 0.8 (loose) .. 1.08 (tight) x nominal
  double spread = 1.0;  // abduction of the extended fingers: 0.6 .. 1.4 x nominal
  double straight_bend_deg = 5;  // extended fingers are never quite straight: 0 .. 14 deg per joint
  double thumb_abduction_deg = 0;  // offset of the thumb's base angles, -10 .. 10
  double thumb_flex_deg = 0;       // offset of the thumb's MCP and IP flexion, -10 .. 10
  std::array<double, kFingers> finger_offset_deg{};  // each finger's own flexion offset, -6 .. 6
  // The person's habit of holding the hand for this pose (added to Scene's wrist angles).
  double wrist_roll_deg = 0, wrist_pitch_deg = 0, wrist_yaw_deg = 0;  // -12 .. 12 each
};

// One synthetic person's body and hand. All lengths in metres.
struct Person {
  std::uint64_t seed = 0;
  double height_m = 1.75;           // 1.50 .. 1.95
  double hand_length_m = 0.19;      // wrist crease to middle fingertip, 0.16 .. 0.21
  double palm_length_m = 0.105;     // wrist crease to the middle finger's knuckle, ~0.55 L
  double palm_width_m = 0.085;      // across the knuckles, ~0.42 .. 0.50 L
  double palm_thickness_m = 0.028;  // 0.022 .. 0.034
  // Finger lengths (knuckle to tip) per finger; the thumb's is metacarpal + two phalanges.
  std::array<double, kFingers> finger_length_m{0.11, 0.075, 0.085, 0.079, 0.063};
  // Proximal, middle and distal share of each finger's length (thumb: metacarpal, proximal,
  // distal).
  std::array<std::array<double, 3>, kFingers> segment_share{};
  std::array<double, kFingers> finger_radius_m{0.0105, 0.0088, 0.0090, 0.0085, 0.0075};
  double thumb_base_along = 0.12;  // thumb CMC, fraction of the palm length from the wrist
  double thumb_base_out = 0.38;    // thumb CMC, fraction of the palm width from the middle (radial)
  double thumb_rest_abduction_deg = 40;  // 30 .. 48: how far the thumb stands off the index
  double wrist_radius_m = 0.027;         // forearm at the wrist, 0.023 .. 0.032
  double elbow_radius_m = 0.042;         // forearm at the elbow, 0.035 .. 0.05
  double upper_arm_radius_m = 0.045;
  double upper_arm_length_m = 0.32;  // shoulder to elbow, ~0.186 height
  double forearm_length_m = 0.26;    // elbow to wrist, ~0.146 height
  double shoulder_width_m = 0.40;    // between the shoulder joints (2 x half), ~0.23 height
  double torso_width_m = 0.36;       // 0.30 .. 0.44
  double torso_depth_m = 0.22;       // 0.17 .. 0.30
  double head_radius_m = 0.095;
  std::array<PoseStyle, 7> style{};  // indexed by Pose
  const PoseStyle& style_of(Pose pose) const { return style[static_cast<std::size_t>(pose)]; }
};
// Deterministic per seed. The distributions are computed here (not by the standard library's
// distribution classes, whose output differs between implementations), so a seed keeps its person
// across compilers.
Person random_person(std::uint64_t seed);

// Small random deviations of one capture from the person's style, degrees.
struct Jitter {
  std::array<double, kFingers> abduction_deg{};            // per finger
  std::array<std::array<double, 3>, kFingers> flex_deg{};  // per finger and joint (MCP, PIP, DIP)
};

// One capture: who, which pose, which hand, and where.
struct Scene {
  Person person;
  Pose pose = Pose::five;
  pointing::Side hand = pointing::Side::right;
  double distance_m = 1.8;       // sensor to the front of the person's torso, 0.8 .. 3 m
  double hand_height_m = 0.0;    // palm centre relative to the sensor's height (z)
  double sensor_height_m = 1.0;  // sensor above the floor the person stands on
  double lateral_m = 0.0;        // y of the person's torso centre
  double body_yaw_deg = 0.0;     // the person turned about z; 0 = facing the sensor
  double hand_forward_m = 0.30;  // palm centre ahead of the torso's front, 0.20 .. 0.45
  double hand_outward_m = 0.05;  // palm centre beyond its shoulder, to its own side (- = across)
  // Hand orientation relative to the pose's base (palm to the sensor, fingers up; see Pose), deg:
  // roll about the hand's long axis, pitch tips the fingers towards (+) / away from the sensor,
  // yaw turns the hand in its palm plane (+ = fingers towards the body's midline). For pointing,
  // yaw is the pointing azimuth (+ = outwards) and pitch its elevation (+ = up).
  double wrist_roll_deg = 0, wrist_pitch_deg = 0, wrist_yaw_deg = 0;
  Jitter jitter;
  double wall_gap_m = 1.5;  // wall behind the torso's front; <= 0: no wall (NaN background)
  double wall_yaw_deg = 0;  // the wall turned about z
};
// A varied capture of that person, pose and hand: distance 1.1 .. 3 m (the hand stays beyond the
// 0.8 m minimum range), the hand between the hips and above the head, 20 .. 45 cm in front of the
// torso, wrist angles in realistic ranges per pose, joint jitter ~ N(0, 4 deg).
Scene random_scene(const Person& person, Pose pose, pointing::Side hand, std::mt19937_64& rng);

// The sensor. Defaults: a Kinect v1's depth camera.
struct Sensor {
  std::uint32_t width = 640, height = 480;
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
  double min_range_m = 0.8, max_range_m = 4.0;  // nothing outside: NaN
  // Disparity: d = subpixels * baseline * focal / z, quantised to integers; the depth step is
  // z^2 / (subpixels * baseline * focal) = 2.85e-3 z^2 m with the defaults.
  bool quantise = true;
  double baseline_m = 0.075, disparity_focal_px = 580, disparity_subpixels = 8;
  bool millimetres = true;        // output depth rounded to mm, as OpenNI gives it
  double disparity_noise = 0.5;   // sigma, subpixel units: sigma_z = 1.44e-3 z^2 (0: none)
  double lateral_noise_px = 0.3;  // sigma of each pixel's sampling position
  bool projector_shadow = true;   // the IR projector's shadow band (left of near objects)
  double edge_jump_m = 0.035;     // a 4-neighbour this much nearer/farther: a discontinuity
  double edge_dropout = 0.5;      // probability a pixel at a discontinuity is missing
  double grazing_deg = 75;        // surfaces seen more obliquely than this start to drop ...
  double grazing_dropout = 0.7;   // ... up to this probability at 85 deg
  double random_dropout = 0.004;  // anywhere
  // The skeleton's hand joint: the palm centre pulled towards the wrist by this much, plus
  // N(0, sigma) per axis, the whole error clamped to max.
  double hand_joint_bias_m = 0.015, hand_joint_sigma_m = 0.02, hand_joint_max_error_m = 0.07;

  // Exact depth: no noise, no dropout, no shadow, no lateral jitter (quantise/mm kept as set).
  static Sensor ideal();
  double depth_step(double z) const;  // the quantisation step at depth z
};

// What each pixel's ray hit first (before any dropout).
enum class Label : std::uint8_t { none, wall, body, arm, hand };

struct Frame {
  geometry::OrganisedCloud cloud;  // width x height of the sensor, NaN for no depth
  std::vector<Label> labels;       // per pixel, row-major like the cloud
  geometry::Point3f hand_joint;    // where a Kinect skeleton (NiTE) would report the hand
  geometry::Point3f palm_centre;   // true palm centre
  geometry::Point3f wrist, elbow;  // skeleton joints with the hand joint's error (independent)
  geometry::Point3f shoulder, neck, head, hip_center;  // skeleton joints (true)
  std::uint32_t hand_pixels = 0;  // finite cloud points on the hand itself
};
Frame render(const Scene& scene, std::mt19937_64& rng);
Frame render(const Scene& scene, const Sensor& sensor, std::mt19937_64& rng);

// The hand's neighbourhood as text, one character per pixel (nearer = darker), rows top-down:
// for looking at a frame in a terminal. radius_m around the hand joint.
std::string ascii_view(const Frame& frame, double radius_m = 0.15);

}  // namespace beckon::handsynth
