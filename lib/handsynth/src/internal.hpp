// Internals of beckon::handsynth: small vector maths, the random numbers (computed here so a seed
// gives the same person everywhere), the primitives the body is made of and the body builder.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "beckon/handsynth/handsynth.hpp"

namespace beckon::handsynth::detail {

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 operator*(V3 a, double s) { return s * a; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 normalised(V3 a) {
  const double n = norm(a);
  return n > 0 ? (1.0 / n) * a : a;
}
// a turned by angle (radians) towards b, both unit and perpendicular: a cos + b sin.
inline V3 towards(V3 a, V3 b, double angle) { return std::cos(angle) * a + std::sin(angle) * b; }
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Uniform [0, 1) from the top 53 bits: the same on every platform.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}
inline double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}
// Standard normal by Box-Muller (one value per call; deterministic everywhere).
inline double normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform01(rng);  // (0, 1]
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}
inline double normal(std::mt19937_64& rng, double mean, double sigma) {
  return mean + sigma * normal(rng);
}

enum class Shape : std::uint8_t { sphere, capsule, ellipsoid, box };

// sphere: a, r. capsule: segment a-b, r. ellipsoid/box: centre a, unit axes e[3], half sizes h[3].
struct Primitive {
  Shape shape = Shape::sphere;
  Label label = Label::body;
  V3 a, b;
  double r = 0;
  V3 e[3];
  double h[3] = {0, 0, 0};
};

struct Body {
  std::vector<Primitive> primitives;  // sensor frame
  bool has_wall = false;
  V3 wall_normal;          // unit, pointing towards the sensor's side
  double wall_offset = 0;  // points p on the wall: dot(wall_normal, p) = wall_offset
  V3 palm_centre, wrist, elbow, shoulder, neck, head, hip_center;
  V3 hand_distal;  // unit: from the wrist towards the knuckles
};

Body build_body(const Scene& scene);

}  // namespace beckon::handsynth::detail
