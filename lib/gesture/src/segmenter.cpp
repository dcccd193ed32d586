#include "beckon/gesture/segmenter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

namespace beckon::gesture {
using namespace skeleton;  // frames and joints

namespace {
constexpr std::int64_t kSlackNs = 1'000'000;

bool usable(const JointSample& j, float min_confidence) {
  return j.confidence >= min_confidence && std::isfinite(j.x) && std::isfinite(j.y) && std::isfinite(j.z);
}

// Angle of shoulder -> hand from straight down (z is up), nullopt when the arm is not tracked.
std::optional<float> arm_from_down_deg(const SkeletonFrame& f, MsrJoint shoulder, MsrJoint hand, MsrJoint wrist,
                                       float min_confidence) {
  const JointSample& s = f[shoulder];
  // The Kinect loses the hand more often than the wrist; either says where the arm is.
  const JointSample& h = usable(f[hand], min_confidence) ? f[hand] : f[wrist];
  if (!usable(s, min_confidence) || !usable(h, min_confidence)) return std::nullopt;
  const float dx = h.x - s.x, dy = h.y - s.y, dz = h.z - s.z;
  const float length = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(length > 1e-3f)) return std::nullopt;
  return std::acos(std::clamp(-dz / length, -1.0f, 1.0f)) * 180.0f / std::numbers::pi_v<float>;
}
}  // namespace

std::optional<bool> is_resting(const SkeletonFrame& frame, const SegmenterOptions& options) {
  const auto left = arm_from_down_deg(frame, left_shoulder, left_hand, left_wrist, options.min_confidence);
  const auto right = arm_from_down_deg(frame, right_shoulder, right_hand, right_wrist, options.min_confidence);
  // One raised arm is enough to say "not resting", whatever the other one does.
  if ((left && *left > options.rest_angle_deg) || (right && *right > options.rest_angle_deg)) return false;
  if (!left || !right) return std::nullopt;
  return true;
}

const char* to_string(SegmentEvent event) {
  switch (event) {
    case SegmentEvent::none: return "none";
    case SegmentEvent::started: return "started";
    case SegmentEvent::finished: return "finished";
    case SegmentEvent::too_short: return "too short";
    case SegmentEvent::too_long: return "too long";
    case SegmentEvent::timed_out: return "timed out";
  }
  return "?";
}

RestSegmenter::RestSegmenter(SegmenterOptions options) : options_(options) {}

void RestSegmenter::reset() {
  state_ = State::waiting_for_rest;
  pre_roll_.clear();
  movement_.clear();
  rest_since_ns_.reset();
  have_last_ = false;
  last_resting_ = false;
}

Segment RestSegmenter::take() { return std::exchange(ready_, Segment{}); }

SegmentEvent RestSegmenter::push(const SkeletonFrame& frame, std::int64_t time_ns) {
  if (have_last_ && time_ns < last_t_) reset();
  have_last_ = true;
  last_t_ = time_ns;
  // A frame whose arms cannot be seen keeps the previous decision: a dropped joint neither
  // starts nor ends a gesture.
  const std::optional<bool> decided = is_resting(frame, options_);
  const bool resting = decided.value_or(last_resting_);
  last_resting_ = resting;
  // 1 ms of slack: frame stamps are rounded to whole ns (15 Hz is 66666666 ns), so three
  // frames must count as 0.2 s.
  const auto hold_ns = static_cast<std::int64_t>(options_.rest_hold_s * 1e9) - kSlackNs;
  const auto pre_roll_ns = static_cast<std::int64_t>(options_.pre_roll_s * 1e9) + kSlackNs;

  if (resting && !rest_since_ns_) rest_since_ns_ = time_ns;
  if (!resting) rest_since_ns_.reset();

  switch (state_) {
    case State::waiting_for_rest:
      if (resting && time_ns - *rest_since_ns_ >= hold_ns) state_ = State::resting;
      if (resting) pre_roll_.push_back({frame, time_ns});
      while (!pre_roll_.empty() && pre_roll_.front().t < time_ns - pre_roll_ns) pre_roll_.pop_front();
      return SegmentEvent::none;
    case State::resting:
      if (resting) {
        pre_roll_.push_back({frame, time_ns});
        while (!pre_roll_.empty() && pre_roll_.front().t < time_ns - pre_roll_ns) pre_roll_.pop_front();
        return SegmentEvent::none;
      }
      movement_.assign(pre_roll_.begin(), pre_roll_.end());
      movement_.push_back({frame, time_ns});
      pre_roll_.clear();
      move_start_ns_ = time_ns;
      state_ = State::moving;
      return SegmentEvent::started;
    case State::moving:
      movement_.push_back({frame, time_ns});
      if (resting && time_ns - *rest_since_ns_ >= hold_ns) return end_movement(*rest_since_ns_);
      if (time_ns - move_start_ns_ > static_cast<std::int64_t>(options_.timeout_s * 1e9)) {
        movement_.clear();
        pre_roll_.clear();
        state_ = State::waiting_for_rest;
        rest_since_ns_.reset();
        return SegmentEvent::timed_out;
      }
      return SegmentEvent::none;
  }
  return SegmentEvent::none;
}

SegmentEvent RestSegmenter::end_movement(std::int64_t rest_start_ns) {
  last_duration_s_ = static_cast<double>(rest_start_ns - move_start_ns_) * 1e-9;
  state_ = State::resting;
  // The trailing rest is the pre-roll of whatever comes next.
  const std::int64_t now = movement_.back().t;
  pre_roll_.clear();
  for (const Timed& t : movement_)
    if (t.t >= now - static_cast<std::int64_t>(options_.pre_roll_s * 1e9) - kSlackNs) pre_roll_.push_back(t);
  SegmentEvent event = SegmentEvent::finished;
  if (last_duration_s_ < options_.min_duration_s) event = SegmentEvent::too_short;
  else if (last_duration_s_ > options_.max_duration_s) event = SegmentEvent::too_long;
  else {
    ready_.frames.clear();
    ready_.frames.reserve(movement_.size());
    for (const Timed& t : movement_) ready_.frames.push_back(t.frame);
    ready_.start_ns = movement_.front().t;
    ready_.end_ns = movement_.back().t;
  }
  movement_.clear();
  return event;
}

}  // namespace beckon::gesture
