// Cutting a continuous skeleton stream into gestures (seed 000): a gesture starts when the body
// leaves the resting pose (both arms lying along the body) and ends when it is back in it.
// Durations outside [min, max] are reported, not classified; a body that never comes back to rest
// is given up after a timeout, so memory stays bounded however long the stream is.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "beckon/skeleton/msr_action3d.hpp"

namespace beckon::gesture {

struct SegmenterOptions {
  float rest_angle_deg = 30;    // an arm rests when shoulder -> hand is this close to straight down
  double rest_hold_s = 0.2;     // rest this long ends a gesture, and arms a new one
  double pre_roll_s = 0.2;      // resting frames kept before the movement (templates start at rest)
  double min_duration_s = 0.4;  // shorter movements are twitches
  double max_duration_s = 6.0;  // longer ones are not one gesture
  double timeout_s = 10.0;      // moving this long without rest: drop it and wait for rest
  float min_confidence = 0.5;   // joints below it do not decide rest or movement
};

// Whether both arms rest, neither can be told (nullopt: joints not tracked), or not.
std::optional<bool> is_resting(const skeleton::SkeletonFrame& frame, const SegmenterOptions& options = {});

struct Segment {
  std::vector<skeleton::SkeletonFrame> frames;
  std::int64_t start_ns = 0;  // time of the first frame
  std::int64_t end_ns = 0;    // time of the last frame
};

enum class SegmentEvent {
  none,       // nothing new
  started,    // the body left the resting pose
  finished,   // a gesture of acceptable length: take() it
  too_short,  // back at rest sooner than min_duration_s (dropped)
  too_long,   // back at rest after more than max_duration_s (dropped)
  timed_out,  // no rest within timeout_s (dropped; waits for rest again)
};

const char* to_string(SegmentEvent event);

class RestSegmenter {
 public:
  explicit RestSegmenter(SegmenterOptions options = {});
  // Frames must come in time order (a frame older than the last one restarts the segmenter,
  // as a replayed clip starting again does).
  SegmentEvent push(const skeleton::SkeletonFrame& frame, std::int64_t time_ns);
  // The gesture that the last push() reported finished (empty otherwise).
  Segment take();
  // Forget everything (the body was lost); wait for rest again.
  void reset();
  bool moving() const { return state_ == State::moving; }
  // Duration of the gesture reported by the last too_short / too_long / finished event.
  double last_duration_s() const { return last_duration_s_; }

 private:
  enum class State { waiting_for_rest, resting, moving };
  struct Timed {
    skeleton::SkeletonFrame frame;
    std::int64_t t;
  };
  SegmentEvent end_movement(std::int64_t rest_start_ns);

  SegmenterOptions options_;
  State state_ = State::waiting_for_rest;
  std::deque<Timed> pre_roll_;      // recent resting frames
  std::vector<Timed> movement_;     // frames since the body left rest (pre-roll first)
  std::int64_t move_start_ns_ = 0;  // first non-resting frame
  std::optional<std::int64_t> rest_since_ns_;  // start of the current run of resting frames
  std::int64_t last_t_ = 0;
  bool have_last_ = false;
  bool last_resting_ = false;  // decision of the last frame that could be decided
  Segment ready_;
  double last_duration_s_ = 0;
};

}  // namespace beckon::gesture
