// The pointing of one person over the last seconds, kept frame by frame so the interest over an
// utterance is a sum when it ends: each frame's P(target | pose) is worked out when the frame
// arrives (the person is still speaking), and only the objects within the cull are kept.
#pragma once

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "beckon/deixis/deixis.hpp"
#include "beckon/deixis/world.hpp"

namespace beckon::deixis {

class PointingHistory {
 public:
  // Frames older than keep_s before the newest are dropped; interest is capped per frame at
  // max_gap_s (Interest).
  explicit PointingHistory(double keep_s = 20, double max_gap_s = 0.5)
      : keep_s_(keep_s), max_gap_s_(max_gap_s) {}

  // One frame at t_s: the pointing ray (nullopt when the person is not pointing, or the joints
  // are unusable) and where the person's eyes are (nullopt when unknown).
  void add(double t_s, const std::optional<Ray>& ray, const std::optional<Vec3>& viewpoint,
           const World& world, const Options& options, double floor_z);

  struct Window {
    std::map<std::string, double> interest;  // seconds per object id (seed 003)
    std::optional<Vec3> floor;               // where the last pointing ray met the floor
    std::optional<Vec3> viewpoint;           // the person's last known eyes
    int frames = 0, pointing_frames = 0;
  };
  // What the frames from t0_s to t1_s (inclusive) add up to.
  Window between(double t0_s, double t1_s) const;

  bool empty() const { return frames_.empty(); }
  double newest() const { return frames_.empty() ? 0.0 : frames_.back().t; }
  void clear() { frames_.clear(); }

 private:
  struct Frame {
    double t = 0;
    bool pointing = false;
    std::vector<std::pair<std::string, double>> probabilities;  // non-zero only
    std::optional<Vec3> floor, viewpoint;
  };
  double keep_s_, max_gap_s_;
  std::deque<Frame> frames_;
};

// P(target | pose) over a world, skipping objects that cannot be within the cull (their
// bounding sphere lies beyond it) before the exact nearest-point angle: the same result as
// target_probabilities(ray, objects, options), at a fraction of the cost in a large world.
std::vector<double> culled_probabilities(const Ray& ray, const std::vector<Object>& objects,
                                         const Options& options);

}  // namespace beckon::deixis
