// The Kinect v1 renderer of beckon::handsynth: ray casting of the body's primitives, each only over
// the pixels of its projected bounding box, then the sensor's degradations.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "internal.hpp"

namespace beckon::handsynth {

using detail::Body;
using detail::Primitive;
using detail::Shape;
using detail::V3;

Sensor Sensor::ideal() {
  Sensor s;
  s.disparity_noise = 0;
  s.lateral_noise_px = 0;
  s.projector_shadow = false;
  s.edge_dropout = 0;
  s.grazing_dropout = 0;
  s.random_dropout = 0;
  return s;
}

double Sensor::depth_step(double z) const {
  return z * z / (disparity_subpixels * baseline_m * disparity_focal_px);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// First hit along the unit ray from the origin, as a distance along it; inf for none.
double hit_sphere(V3 c, double r, V3 dir) {
  const double b = detail::dot(dir, c);
  const double disc = b * b - (detail::dot(c, c) - r * r);
  if (disc < 0) return kInf;
  const double t = b - std::sqrt(disc);
  return t > 0 ? t : kInf;
}

double hit_capsule(const Primitive& p, V3 dir) {
  using detail::dot;
  const V3 ba = p.b - p.a, oa = -p.a;
  const double baba = dot(ba, ba), bard = dot(ba, dir), baoa = dot(ba, oa);
  const double rdoa = dot(dir, oa), oaoa = dot(oa, oa);
  const double a = baba - bard * bard;
  if (a < 1e-12 * baba) return std::min(hit_sphere(p.a, p.r, dir), hit_sphere(p.b, p.r, dir));
  const double b = baba * rdoa - baoa * bard;
  const double c = baba * oaoa - baoa * baoa - p.r * p.r * baba;
  const double h = b * b - a * c;
  if (h < 0) return kInf;
  const double t = (-b - std::sqrt(h)) / a;
  const double y = baoa + t * bard;
  if (y > 0 && y < baba) return t > 0 ? t : kInf;
  return hit_sphere(y <= 0 ? p.a : p.b, p.r, dir);
}

double hit_ellipsoid(const Primitive& p, V3 dir) {
  using detail::dot;
  V3 o, d;
  double* oo[3] = {&o.x, &o.y, &o.z};
  double* dd[3] = {&d.x, &d.y, &d.z};
  for (int i = 0; i < 3; ++i) {
    *oo[i] = -dot(p.a, p.e[i]) / p.h[i];
    *dd[i] = dot(dir, p.e[i]) / p.h[i];
  }
  const double a = dot(d, d), b = dot(o, d), c = dot(o, o) - 1;
  const double disc = b * b - a * c;
  if (disc < 0) return kInf;
  const double t = (-b - std::sqrt(disc)) / a;
  return t > 0 ? t : kInf;
}

double hit_box(const Primitive& p, V3 dir) {
  using detail::dot;
  double lo = 0, hi = kInf;
  for (int i = 0; i < 3; ++i) {
    const double o = -dot(p.a, p.e[i]), d = dot(dir, p.e[i]);
    if (std::abs(d) < 1e-12) {
      if (std::abs(o) > p.h[i]) return kInf;
      continue;
    }
    double t1 = (-p.h[i] - o) / d, t2 = (p.h[i] - o) / d;
    if (t1 > t2) std::swap(t1, t2);
    lo = std::max(lo, t1);
    hi = std::min(hi, t2);
    if (lo > hi) return kInf;
  }
  return lo > 0 ? lo : kInf;
}

double hit(const Primitive& p, V3 dir) {
  switch (p.shape) {
    case Shape::sphere:
      return hit_sphere(p.a, p.r, dir);
    case Shape::capsule:
      return hit_capsule(p, dir);
    case Shape::ellipsoid:
      return hit_ellipsoid(p, dir);
    case Shape::box:
      return hit_box(p, dir);
  }
  return kInf;
}

// The primitive's axis-aligned bounding box.
void bounds(const Primitive& p, V3& lo, V3& hi) {
  V3 c, half;
  switch (p.shape) {
    case Shape::sphere:
      c = p.a;
      half = {p.r, p.r, p.r};
      break;
    case Shape::capsule:
      c = 0.5 * (p.a + p.b);
      half = {0.5 * std::abs(p.a.x - p.b.x) + p.r, 0.5 * std::abs(p.a.y - p.b.y) + p.r,
              0.5 * std::abs(p.a.z - p.b.z) + p.r};
      break;
    case Shape::ellipsoid:
      c = p.a;
      for (int k = 0; k < 3; ++k) {
        double s = 0;
        for (int i = 0; i < 3; ++i) {
          const double e = k == 0 ? p.e[i].x : k == 1 ? p.e[i].y : p.e[i].z;
          s += (p.h[i] * e) * (p.h[i] * e);
        }
        (k == 0 ? half.x : k == 1 ? half.y : half.z) = std::sqrt(s);
      }
      break;
    case Shape::box:
      c = p.a;
      for (int i = 0; i < 3; ++i) {
        half.x += std::abs(p.h[i] * p.e[i].x);
        half.y += std::abs(p.h[i] * p.e[i].y);
        half.z += std::abs(p.h[i] * p.e[i].z);
      }
      break;
  }
  lo = c - half;
  hi = c + half;
}

// Per-pixel randomness: splitmix64, seeded from the caller's generator once per frame (the
// standard engine is too slow for a few draws per pixel).
struct PixelRandom {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  static double unit16(std::uint64_t bits, int k) {
    return static_cast<double>((bits >> (16 * k)) & 0xffff) * (1.0 / 65536.0);
  }
  static double unit32(std::uint64_t bits, int k) {
    return static_cast<double>((bits >> (32 * k)) & 0xffffffffULL) * (1.0 / 4294967296.0);
  }
  // About N(0, 1): the sum of four uniforms (Irwin-Hall), scaled; tails end at 3.46 sigma.
  double normal() {
    const std::uint64_t b = next();
    return (unit16(b, 0) + unit16(b, 1) + unit16(b, 2) + unit16(b, 3) - 2.0) * 1.7320508075688772;
  }
};

geometry::Point3f nan_point() {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  return {nan, nan, nan};
}

}  // namespace

Frame render(const Scene& scene, std::mt19937_64& rng) { return render(scene, Sensor{}, rng); }

Frame render(const Scene& scene, const Sensor& sensor, std::mt19937_64& rng) {
  const Body body = detail::build_body(scene);
  const std::uint32_t W = sensor.width, Hh = sensor.height;
  const std::size_t N = static_cast<std::size_t>(W) * Hh;

  PixelRandom pixel_random{rng()};
  // Each pixel's ray, its sampling position jittered (the sensor's small lateral error).
  std::vector<V3> dirs(N);
  {
    const double a = sensor.lateral_noise_px * 2.449489742783178;  // triangular: sigma = a/sqrt6
    for (std::uint32_t v = 0; v < Hh; ++v) {
      for (std::uint32_t u = 0; u < W; ++u) {
        double ju = 0, jv = 0;
        if (a > 0) {
          const std::uint64_t b = pixel_random.next();
          ju = a * (PixelRandom::unit16(b, 0) - PixelRandom::unit16(b, 1));
          jv = a * (PixelRandom::unit16(b, 2) - PixelRandom::unit16(b, 3));
        }
        dirs[v * W + u] = detail::normalised(
            {1.0, -(u + ju - sensor.cx) / sensor.fx, -(v + jv - sensor.cy) / sensor.fy});
      }
    }
  }
  std::vector<double> depth(N, kInf);
  Frame frame;
  frame.labels.assign(N, Label::none);
  if (body.has_wall) {
    for (std::size_t i = 0; i < N; ++i) {
      const double den = detail::dot(body.wall_normal, dirs[i]);
      if (std::abs(den) < 1e-9) continue;
      const double t = body.wall_offset / den;
      if (t > 0) {
        depth[i] = t * dirs[i].x;
        frame.labels[i] = Label::wall;
      }
    }
  }
  // Nearest first, so that a pixel already nearer than a primitive's bounding box skips it.
  struct Boxed {
    const Primitive* p;
    V3 lo, hi;
  };
  std::vector<Boxed> boxed;
  boxed.reserve(body.primitives.size());
  for (const Primitive& p : body.primitives) {
    Boxed b{&p, {}, {}};
    bounds(p, b.lo, b.hi);
    boxed.push_back(b);
  }
  std::sort(boxed.begin(), boxed.end(),
            [](const Boxed& a, const Boxed& b) { return a.lo.x < b.lo.x; });
  for (const Boxed& box : boxed) {
    const Primitive& p = *box.p;
    const V3 lo = box.lo, hi = box.hi;
    if (hi.x <= 0.05) continue;  // behind the sensor
    int u0 = 0, u1 = static_cast<int>(W) - 1, v0 = 0, v1 = static_cast<int>(Hh) - 1;
    if (lo.x > 0.05) {
      double umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
      for (int k = 0; k < 8; ++k) {
        const V3 q{(k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z};
        const double u = sensor.cx - sensor.fx * q.y / q.x, v = sensor.cy - sensor.fy * q.z / q.x;
        umin = std::min(umin, u);
        umax = std::max(umax, u);
        vmin = std::min(vmin, v);
        vmax = std::max(vmax, v);
      }
      const double margin = 2 + 3 * sensor.lateral_noise_px;
      u0 = std::max(u0, static_cast<int>(std::floor(umin - margin)));
      u1 = std::min(u1, static_cast<int>(std::ceil(umax + margin)));
      v0 = std::max(v0, static_cast<int>(std::floor(vmin - margin)));
      v1 = std::min(v1, static_cast<int>(std::ceil(vmax + margin)));
    }
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * W + u;
        if (depth[i] <= lo.x) continue;
        const double t = hit(p, dirs[i]);
        if (t == kInf) continue;
        const double z = t * dirs[i].x;
        if (z < depth[i]) {
          depth[i] = z;
          frame.labels[i] = p.label;
        }
      }
    }
  }

  // The sensor: which pixels get no depth.
  std::vector<std::uint8_t> lost(N, 0);
  if (sensor.projector_shadow) {
    // The IR projector sits baseline_m to the camera's right (-y): a pixel is dark when a nearer
    // surface takes the projector's ray to it. Rows are epipolar lines; scan each right to left.
    const double fb = sensor.fx * sensor.baseline_m;
    for (std::uint32_t v = 0; v < Hh; ++v) {
      double min_column = kInf;
      for (std::uint32_t k = 0; k < W; ++k) {
        const std::uint32_t u = W - 1 - k;
        const std::size_t i = v * W + u;
        if (depth[i] == kInf) continue;
        const double column = u - fb / depth[i];
        if (column > min_column + 0.25) lost[i] = 1;
        min_column = std::min(min_column, column);
      }
    }
  }
  const auto near_jump = [&](std::size_t i, std::size_t j) {
    return depth[j] == kInf || std::abs(depth[j] - depth[i]) > sensor.edge_jump_m;
  };
  const double grazing_tan2 =
      std::pow(std::tan(std::min(sensor.grazing_deg, 89.9) * detail::kDeg), 2);
  for (std::uint32_t v = 0; v < Hh; ++v) {
    for (std::uint32_t u = 0; u < W; ++u) {
      const std::size_t i = v * W + u;
      if (depth[i] == kInf || lost[i]) continue;
      const bool edge = (u > 0 && near_jump(i, i - 1)) || (u + 1 < W && near_jump(i, i + 1)) ||
                        (v > 0 && near_jump(i, i - W)) || (v + 1 < Hh && near_jump(i, i + W));
      const std::uint64_t bits = pixel_random.next();
      const double chance = PixelRandom::unit32(bits, 0);
      if (edge) {
        if (chance < sensor.edge_dropout) lost[i] = 1;
        continue;
      }
      if (sensor.grazing_dropout > 0 && u > 0 && v > 0 && u + 1 < W && v + 1 < Hh) {
        const double gx = 0.5 * (depth[i + 1] - depth[i - 1]);
        const double gy = 0.5 * (depth[i + W] - depth[i - W]);
        const double footprint = depth[i] / sensor.fx;
        const double slope2 = (gx * gx + gy * gy) / (footprint * footprint);
        if (slope2 > grazing_tan2) {
          const double angle = std::atan(std::sqrt(slope2)) / detail::kDeg;
          const double p =
              std::min(1.0, (angle - sensor.grazing_deg) / 10.0) * sensor.grazing_dropout;
          if (chance < p) lost[i] = 1;
        }
      }
      if (PixelRandom::unit32(bits, 1) < sensor.random_dropout) lost[i] = 1;
    }
  }

  // Depth: disparity noise, 1/8 px quantisation, millimetres, the range.
  frame.cloud.width = W;
  frame.cloud.height = Hh;
  frame.cloud.points.assign(N, nan_point());
  const double k_of_z = sensor.disparity_subpixels * sensor.baseline_m * sensor.disparity_focal_px;
  for (std::uint32_t v = 0; v < Hh; ++v) {
    for (std::uint32_t u = 0; u < W; ++u) {
      const std::size_t i = v * W + u;
      if (depth[i] == kInf || lost[i]) continue;
      double z = depth[i];
      if (sensor.quantise || sensor.disparity_noise > 0) {
        double k = k_of_z / z;
        if (sensor.disparity_noise > 0) k += sensor.disparity_noise * pixel_random.normal();
        if (sensor.quantise) k = std::floor(k + 0.5);
        if (k <= 0) continue;
        z = k_of_z / k;
      }
      if (sensor.millimetres) z = std::floor(z * 1000.0 + 0.5) / 1000.0;
      if (z < sensor.min_range_m || z > sensor.max_range_m) continue;
      geometry::Point3f& pt = frame.cloud.points[i];
      pt.x = static_cast<float>(z);
      pt.y = static_cast<float>(-(u - sensor.cx) * z / sensor.fx);
      pt.z = static_cast<float>(-(v - sensor.cy) * z / sensor.fy);
      if (frame.labels[i] == Label::hand) ++frame.hand_pixels;
    }
  }

  const auto f3 = [](V3 p) {
    return geometry::Point3f{static_cast<float>(p.x), static_cast<float>(p.y),
                             static_cast<float>(p.z)};
  };
  V3 error = -sensor.hand_joint_bias_m * body.hand_distal;
  if (sensor.hand_joint_sigma_m > 0) {
    error = error + sensor.hand_joint_sigma_m *
                        V3{detail::normal(rng), detail::normal(rng), detail::normal(rng)};
  }
  const double e = detail::norm(error);
  if (e > sensor.hand_joint_max_error_m) error = (sensor.hand_joint_max_error_m / e) * error;
  frame.palm_centre = f3(body.palm_centre);
  frame.hand_joint = f3(body.palm_centre + error);
  // The skeleton's wrist and elbow are as uncertain as its hand joint, and independently so:
  // whatever uses their direction (the wrist cut of lib/handpose) must cope with that.
  const auto tracked = [&](V3 p) {
    if (sensor.hand_joint_sigma_m <= 0) return p;
    V3 err = sensor.hand_joint_sigma_m *
             V3{detail::normal(rng), detail::normal(rng), detail::normal(rng)};
    const double n = detail::norm(err);
    if (n > sensor.hand_joint_max_error_m) err = (sensor.hand_joint_max_error_m / n) * err;
    return p + err;
  };
  frame.wrist = f3(tracked(body.wrist));
  frame.elbow = f3(tracked(body.elbow));
  frame.shoulder = f3(body.shoulder);
  frame.neck = f3(body.neck);
  frame.head = f3(body.head);
  frame.hip_center = f3(body.hip_center);
  return frame;
}

std::string ascii_view(const Frame& frame, double radius_m) {
  const geometry::OrganisedCloud& c = frame.cloud;
  const geometry::Point3f& hj = frame.hand_joint;
  if (c.width == 0 || !(hj.x > 0)) return {};
  // The window is the radius seen at the hand joint's depth, with the default intrinsics.
  const double fx = 525, cx = 319.5, cy = 239.5;
  const int uc = static_cast<int>(std::lround(cx - fx * hj.y / hj.x));
  const int vc = static_cast<int>(std::lround(cy - fx * hj.z / hj.x));
  const int half = static_cast<int>(std::lround(radius_m * fx / hj.x));
  static const std::string ramp = "@%#*+=-:.";
  std::string out;
  for (int v = vc - half; v <= vc + half; ++v) {
    if (v < 0 || v >= static_cast<int>(c.height)) continue;
    for (int u = uc - half; u <= uc + half; ++u) {
      char ch = ' ';
      if (u >= 0 && u < static_cast<int>(c.width)) {
        const geometry::Point3f& p =
            c.at(static_cast<std::uint32_t>(u), static_cast<std::uint32_t>(v));
        if (geometry::finite(p)) {
          const double rel = (p.x - (hj.x - radius_m)) / (2 * radius_m);
          ch = rel < 0 ? '@' : rel >= 1 ? ' ' : ramp[static_cast<std::size_t>(rel * ramp.size())];
        } else {
          ch = frame.labels.empty() ||
                       frame.labels[static_cast<std::size_t>(v) * c.width + u] == Label::none
                   ? ' '
                   : '_';  // a surface the sensor lost
        }
      }
      out += ch;
    }
    out += '\n';
  }
  return out;
}

}  // namespace beckon::handsynth
