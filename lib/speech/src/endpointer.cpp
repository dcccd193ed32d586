#include "beckon/speech/endpointer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace beckon::speech {

double frame_level_db(std::span<const std::int16_t> frame) {
  if (frame.empty()) return -120;
  double sum = 0, mean = 0;
  for (const std::int16_t s : frame) mean += s;
  mean /= static_cast<double>(frame.size());  // DC offset of cheap microphones is not sound
  for (const std::int16_t s : frame) sum += (s - mean) * (s - mean);
  const double ms = sum / static_cast<double>(frame.size()) / (32768.0 * 32768.0);
  return ms <= 1e-12 ? -120 : 10 * std::log10(ms);
}

bool window_is_voiced(std::span<const std::int16_t> window, int sample_rate) {
  const std::size_t min_lag = static_cast<std::size_t>(sample_rate / 400);
  const std::size_t max_lag = static_cast<std::size_t>(sample_rate / 60);
  if (window.size() < max_lag + min_lag) return false;
  double mean = 0;
  for (const std::int16_t s : window) mean += s;
  mean /= static_cast<double>(window.size());
  std::vector<double> x(window.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = window[i] - mean;
  double best = 0;
  for (std::size_t lag = min_lag; lag <= max_lag && lag < x.size(); ++lag) {
    double xy = 0, xx = 0, yy = 0;
    for (std::size_t i = 0; i + lag < x.size(); ++i) {
      xy += x[i] * x[i + lag];
      xx += x[i] * x[i];
      yy += x[i + lag] * x[i + lag];
    }
    if (xx > 0 && yy > 0) best = std::max(best, xy / std::sqrt(xx * yy));
  }
  return best > 0.5;
}

namespace {
int frames_of(double ms, double frame_ms) { return std::max(1, static_cast<int>(std::lround(ms / frame_ms))); }
}  // namespace

Endpointer::Endpointer(const EndpointerOptions& options)
    : options_(options),
      frame_samples_(static_cast<std::size_t>(std::lround(options.sample_rate * options.frame_ms / 1000))),
      start_frames_(frames_of(options.start_ms, options.frame_ms)),
      start_window_frames_(std::min(64, frames_of(options.start_window_ms, options.frame_ms))),
      short_pause_frames_(frames_of(options.short_pause_ms, options.frame_ms)),
      long_pause_frames_(frames_of(options.long_pause_ms, options.frame_ms)),
      max_frames_(frames_of(options.max_speech_ms, options.frame_ms)),
      min_frames_(frames_of(options.min_speech_ms, options.frame_ms)) {}

void Endpointer::reset() {
  in_speech_ = false;
  short_pause_sent_ = false;
  loud_bits_ = 0;
  recent_loud_ = 0;
  quiet_run_ = 0;
  speech_frames_ = 0;
}

EndpointEvent Endpointer::feed_frame(std::span<const std::int16_t> frame) {
  const double level = frame_level_db(frame);
  const std::uint64_t frame_start = position_;
  position_ += frame.size();

  // Noise floor: falls at once to a quieter frame, rises slowly (about 3 dB/s at 10 ms frames)
  // so speech does not lift it but a fan switched on is learnt within seconds.
  if (!floor_known_) {
    floor_db_ = level;
    floor_known_ = true;
  } else if (level < floor_db_) {
    floor_db_ = level;
  } else if (!in_speech_) {
    floor_db_ = std::min(level, floor_db_ + 0.03);
  }
  const double floor = std::max(floor_db_, -90.0);
  const bool loud = level > floor + options_.start_db && level > options_.min_level_db;
  const bool quiet = level < floor + options_.end_db || level < options_.min_level_db;

  const std::uint64_t oldest = std::uint64_t{1} << (start_window_frames_ - 1);
  if (loud_bits_ & oldest) --recent_loud_;
  loud_bits_ = ((loud_bits_ << 1) & ((oldest << 1) - 1)) | (loud ? 1 : 0);
  if (loud) ++recent_loud_;

  if (!in_speech_) {
    if (recent_loud_ >= start_frames_) {
      in_speech_ = true;
      short_pause_sent_ = false;
      quiet_run_ = 0;
      speech_frames_ = start_window_frames_;
      // Speech began at the first loud frame of the window.
      int back = start_window_frames_ - 1;
      while (back > 0 && !(loud_bits_ & (std::uint64_t{1} << back))) --back;
      const std::uint64_t offset = static_cast<std::uint64_t>(back) * frame.size();
      speech_start_ = frame_start >= offset ? frame_start - offset : 0;
      last_loud_end_ = position_;
      return EndpointEvent::speech_started;
    }
    return EndpointEvent::none;
  }

  ++speech_frames_;
  if (!quiet) {
    quiet_run_ = 0;
    short_pause_sent_ = false;
    last_loud_end_ = position_;
  } else {
    ++quiet_run_;
  }
  const int voiced_frames = speech_frames_ - quiet_run_;
  if (speech_frames_ >= max_frames_) {
    // Nobody speaks for ten seconds without a pause: a new steady noise (a fan, a motor) that
    // the slowly rising floor has not learnt yet. Learn it now.
    reset();
    floor_db_ = level;
    return EndpointEvent::discarded;
  }
  if (quiet_run_ >= long_pause_frames_) {
    const bool too_short = voiced_frames < min_frames_;
    reset();
    return too_short ? EndpointEvent::discarded : EndpointEvent::speech_ended;
  }
  if (quiet_run_ >= short_pause_frames_ && !short_pause_sent_ && voiced_frames >= min_frames_) {
    short_pause_sent_ = true;
    return EndpointEvent::short_pause;
  }
  return EndpointEvent::none;
}

}  // namespace beckon::speech
