#include "beckon/deixis/history.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "beckon/pointing/vector_ops.hpp"

namespace beckon::deixis {

std::vector<double> culled_probabilities(const Ray& ray, const std::vector<Object>& objects,
                                         const Options& options) {
  const double cull = options.cull_deg * std::numbers::pi / 180;
  std::vector<double> angles(objects.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const Object& o = objects[i];
    const double centre = angle_to(ray, o.position);
    if (options.aim == Aim::nearest_point) {
      // No point of the box is nearer the ray than the centre's angle less the angle its
      // bounding sphere subtends (when the origin is outside that sphere).
      const double distance = norm(o.position - ray.origin), radius = norm(o.extent);
      if (distance > radius && centre - std::asin(radius / distance) > cull) continue;
      angles[i] = angle_to(ray, o, Aim::nearest_point);
    } else {
      angles[i] = centre;
    }
  }
  return target_probabilities(angles, options);
}

void PointingHistory::add(double t_s, const std::optional<Ray>& ray,
                          const std::optional<Vec3>& viewpoint, const World& world,
                          const Options& options, double floor_z) {
  if (!std::isfinite(t_s)) return;
  if (!frames_.empty() && t_s < frames_.back().t) frames_.clear();  // time went back: a new run
  Frame f;
  f.t = t_s;
  f.viewpoint = viewpoint;
  if (ray) {
    f.pointing = true;
    const std::vector<double> p = culled_probabilities(*ray, world.objects, options);
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p[i] > 0) f.probabilities.emplace_back(world.objects[i].id, p[i]);
    f.floor = floor_point(*ray, floor_z);
  }
  frames_.push_back(std::move(f));
  while (!frames_.empty() && frames_.front().t < t_s - keep_s_) frames_.pop_front();
}

PointingHistory::Window PointingHistory::between(double t0_s, double t1_s) const {
  Window w;
  Interest interest(max_gap_s_);
  std::vector<std::string> ids;
  std::vector<double> p;
  for (const Frame& f : frames_) {
    if (f.t < t0_s || f.t > t1_s) continue;
    ++w.frames;
    if (f.viewpoint) w.viewpoint = f.viewpoint;
    if (!f.pointing) {
      interest.gap();
      continue;
    }
    ++w.pointing_frames;
    ids.clear();
    p.clear();
    for (const auto& [id, probability] : f.probabilities) {
      ids.push_back(id);
      p.push_back(probability);
    }
    interest.add(f.t, ids, p);
    if (f.floor) w.floor = f.floor;
  }
  w.interest = interest.all();
  return w;
}

}  // namespace beckon::deixis
