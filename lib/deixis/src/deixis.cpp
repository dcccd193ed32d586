#include "beckon/deixis/deixis.hpp"

#include "beckon/pointing/vector_ops.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace beckon::deixis {
namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The point of the box nearest p.
Vec3 clamp_to(const Object& o, const Vec3& p) {
  const auto axis = [](double v, double centre, double half) {
    return std::clamp(v, centre - std::abs(half), centre + std::abs(half));
  };
  return {axis(p.x, o.position.x, o.extent.x), axis(p.y, o.position.y, o.extent.y),
          axis(p.z, o.position.z, o.extent.z)};
}

// Whether the ray passes through the box (the slab test).
bool hits(const Ray& ray, const Object& o) {
  double near = 0, far = std::numeric_limits<double>::infinity();
  const double origin[3] = {ray.origin.x, ray.origin.y, ray.origin.z};
  const double dir[3] = {ray.direction.x, ray.direction.y, ray.direction.z};
  const double centre[3] = {o.position.x, o.position.y, o.position.z};
  const double half[3] = {std::abs(o.extent.x), std::abs(o.extent.y), std::abs(o.extent.z)};
  for (int i = 0; i < 3; ++i) {
    const double lo = centre[i] - half[i], hi = centre[i] + half[i];
    if (std::abs(dir[i]) < 1e-12) {
      if (origin[i] < lo || origin[i] > hi) return false;
      continue;
    }
    double t0 = (lo - origin[i]) / dir[i], t1 = (hi - origin[i]) / dir[i];
    if (t0 > t1) std::swap(t0, t1);
    near = std::max(near, t0);
    far = std::min(far, t1);
    if (near > far) return false;
  }
  return true;
}

}  // namespace

const char* to_string(RayKind kind) {
  switch (kind) {
    case RayKind::shoulder_wrist:
      return "shoulder-wrist";
    case RayKind::elbow_wrist:
      return "elbow-wrist";
    case RayKind::shoulder_elbow_wrist:
      return "shoulder-elbow-wrist";
    case RayKind::eye_fingertip:
      return "eye-fingertip";
  }
  return "?";
}

std::optional<RayKind> parse_ray_kind(const std::string& text) {
  for (const RayKind k : {RayKind::shoulder_wrist, RayKind::elbow_wrist,
                          RayKind::shoulder_elbow_wrist, RayKind::eye_fingertip})
    if (text == to_string(k)) return k;
  return std::nullopt;
}

std::optional<Ray> ray_through(const Vec3& from, const Vec3& to) {
  if (!finite(from) || !finite(to)) return std::nullopt;
  const Vec3 d = to - from;
  const double n = norm(d);
  if (!(n > 1e-6)) return std::nullopt;
  return Ray{to, (1.0 / n) * d};
}

std::optional<Ray> fitted_ray(const Vec3& shoulder, const Vec3& elbow, const Vec3& wrist) {
  if (!finite(shoulder) || !finite(elbow) || !finite(wrist)) return std::nullopt;
  const std::optional<Vec3> d = pointing::fit_ray(shoulder, elbow, wrist);
  if (!d || !finite(*d)) return std::nullopt;
  return Ray{wrist, *d};
}

double angle_to(const Ray& ray, const Vec3& p) {
  const Vec3 v = p - ray.origin;
  const double n = norm(v);
  if (!(n > 1e-9)) return std::numbers::pi;
  return std::acos(std::clamp(dot(v, ray.direction) / n, -1.0, 1.0));
}

double angle_to(const Ray& ray, const Object& object, Aim aim) {
  if (aim == Aim::centre) return angle_to(ray, object.position);
  if (hits(ray, object)) return 0;
  // The box point nearest each point of the ray; its angle falls and then rises along the ray,
  // so a ternary search over the ray's length up to beyond the box finds the least.
  const double reach = norm(object.position - ray.origin) + norm(object.extent) + 1.0;
  const auto angle_at = [&](double t) {
    return angle_to(ray, clamp_to(object, ray.origin + t * ray.direction));
  };
  double lo = 0, hi = 2 * reach;
  for (int i = 0; i < 100 && hi - lo > 1e-6; ++i) {
    const double a = lo + (hi - lo) / 3, b = hi - (hi - lo) / 3;
    if (angle_at(a) <= angle_at(b))
      hi = b;
    else
      lo = a;
  }
  return std::min({angle_at(0.5 * (lo + hi)), angle_at(0), angle_to(ray, object.position)});
}

std::vector<double> target_probabilities(const std::vector<double>& angles_rad,
                                         const Options& options) {
  const double cull = options.cull_deg * std::numbers::pi / 180,
               sigma = options.sigma_deg * std::numbers::pi / 180;
  std::vector<double> p(angles_rad.size(), 0.0);
  double total = 0;
  for (std::size_t i = 0; i < angles_rad.size(); ++i) {
    const double a = angles_rad[i];
    if (!std::isfinite(a) || a > cull) continue;
    p[i] = std::exp(-a * a / (2 * sigma * sigma));
    total += p[i];
  }
  if (total > 0)
    for (double& v : p) v /= total;
  return p;
}

std::vector<double> target_probabilities(const Ray& ray, const std::vector<Object>& objects,
                                         const Options& options) {
  std::vector<double> angles;
  angles.reserve(objects.size());
  for (const Object& o : objects) angles.push_back(angle_to(ray, o, options.aim));
  return target_probabilities(angles, options);
}

void Interest::add(double t_s, const std::vector<std::string>& ids,
                   const std::vector<double>& probabilities) {
  if (!std::isfinite(t_s)) return;
  const double dt = last_t_ ? std::clamp(t_s - *last_t_, 0.0, max_gap_s_) : 0.0;
  last_t_ = t_s;
  for (std::size_t i = 0; i < ids.size() && i < probabilities.size(); ++i)
    if (std::isfinite(probabilities[i]) && probabilities[i] > 0)
      seconds_[ids[i]] += probabilities[i] * dt;
}

double Interest::of(const std::string& id) const {
  const auto it = seconds_.find(id);
  return it == seconds_.end() ? 0.0 : it->second;
}

std::vector<std::string> Interest::pointed_at(double threshold_s) const {
  std::vector<std::pair<double, std::string>> ranked;
  for (const auto& [id, s] : seconds_)
    if (s > threshold_s) ranked.emplace_back(s, id);
  std::sort(ranked.begin(), ranked.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> out;
  for (const auto& r : ranked) out.push_back(r.second);
  return out;
}

std::optional<Vec3> floor_point(const Ray& ray, double floor_z, double max_range_m) {
  if (!finite(ray.origin) || !finite(ray.direction) || !(ray.direction.z < -1e-6))
    return std::nullopt;
  const double t = (floor_z - ray.origin.z) / ray.direction.z;
  if (!(t > 0) || t > max_range_m) return std::nullopt;
  return ray.origin + t * ray.direction;
}

}  // namespace beckon::deixis
