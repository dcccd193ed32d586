// Deictic grounding geometry (seed 003): a pointing ray from the arm (or eye and fingertip), the
// angle between it and each object of a world, the 30-degree cull, P(target | pose) Gaussian in
// that angle and normalised over the objects kept, interest = P * dt accumulated over an
// utterance, and the point on the floor a ray meets ("go there" with no object).
// Frame: any right-handed frame with z up (REP 103's sensor or map frame), metres. No bus types.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "beckon/pointing/pointing.hpp"

namespace beckon::deixis {

using pointing::Vec3;

// A ray: where it starts and its unit direction.
struct Ray {
  Vec3 origin, direction;
};

// Which joints make the ray. Seed 003 uses shoulder, elbow and wrist; the VR pointing data has
// the eye and the index fingertip.
enum class RayKind { shoulder_wrist, elbow_wrist, shoulder_elbow_wrist, eye_fingertip };
const char* to_string(RayKind kind);  // "shoulder-wrist", ..., "eye-fingertip"
std::optional<RayKind> parse_ray_kind(const std::string& text);

// From `from` through `to`, starting at `to` (the hand: objects behind it are behind the
// person's reach). nullopt when the points coincide or are not finite.
std::optional<Ray> ray_through(const Vec3& from, const Vec3& to);
// The least-squares line through shoulder, elbow and wrist, starting at the wrist.
std::optional<Ray> fitted_ray(const Vec3& shoulder, const Vec3& elbow, const Vec3& wrist);

// An object of the world: a box of half-sizes `extent` (axis-aligned) around `position`.
struct Object {
  std::string id, cls;
  std::map<std::string, std::string> attributes;  // colour: red, size: large, any key
  Vec3 position, extent;
};

// How an object's angle is measured: to its centre, or to its point nearest the ray (a large
// object pointed at near its edge is still pointed at).
enum class Aim { centre, nearest_point };

// The angle (rad, 0 .. pi) between the ray and the direction from its origin to `p`; pi for a
// point at the origin.
double angle_to(const Ray& ray, const Vec3& p);
// The angle to an object: to its centre, or the least angle to any point of its box (0 when the
// ray passes through it).
double angle_to(const Ray& ray, const Object& object, Aim aim);

struct Options {
  double cull_deg = 30;   // objects farther from the ray than this get no probability
  double sigma_deg = 29;  // seed 003's Table 1 comes out of a sigma near 29 degrees
  Aim aim = Aim::nearest_point;
};

// P(target | pose) for each object, in the order given: Gaussian in the angle, normalised over
// the objects within the cull; 0 beyond it. All 0 when none is within it.
std::vector<double> target_probabilities(const std::vector<double>& angles_rad,
                                         const Options& options);
std::vector<double> target_probabilities(const Ray& ray, const std::vector<Object>& objects,
                                         const Options& options);

// Interest (seed 003): each pose adds P(target | pose) * dt to every object, dt the time since
// the previous pose, capped at max_gap_s (a tracker that drops out for a while does not pour its
// gap into the last object). Seconds of interest per object id.
class Interest {
 public:
  explicit Interest(double max_gap_s = 0.5) : max_gap_s_(max_gap_s) {}
  // One pose at time t (s) with each object's probability (same order as ids).
  void add(double t_s, const std::vector<std::string>& ids,
           const std::vector<double>& probabilities);
  // A time without a usable pose: the next pose starts a new run (no dt across it).
  void gap() { last_t_.reset(); }
  double of(const std::string& id) const;
  // The ids with more than threshold_s of interest (seed 003: 0.3 s), most interest first.
  std::vector<std::string> pointed_at(double threshold_s = 0.3) const;
  const std::map<std::string, double>& all() const { return seconds_; }
  void clear() {
    seconds_.clear();
    last_t_.reset();
  }

 private:
  double max_gap_s_;
  std::optional<double> last_t_;
  std::map<std::string, double> seconds_;
};

// Where the ray meets the floor z = floor_z, ahead of its origin: nullopt when it points level
// or up (at the sky), or the meeting point is farther than max_range_m.
std::optional<Vec3> floor_point(const Ray& ray, double floor_z, double max_range_m = 30);

}  // namespace beckon::deixis
