// Endpointing of a continuous 16 kHz stream: where speech starts and ends, from frame energy
// against an adaptive noise floor. Pure C++, no decoder: the recogniser feeds it and asks it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace beckon::speech {

struct EndpointerOptions {
  int sample_rate = 16000;
  double frame_ms = 10;
  double start_db = 12;        // a frame is loud when this far above the noise floor...
  double min_level_db = -55;   // ...and above this absolute level (dBFS), so hiss never "speaks"
  double start_ms = 60;        // loud for this long (within start_window_ms) starts speech
  double start_window_ms = 100;
  double end_db = 8;           // quiet again = below floor + end_db
  double short_pause_ms = 100; // end here when the decoder says the sentence is complete
  double long_pause_ms = 500;  // end here in any case
  double max_speech_ms = 10000; // longer "speech" is steady noise: discarded, and the floor learns it
  double min_speech_ms = 120;  // shorter bursts (clicks, knocks) are not speech
};

enum class EndpointEvent { none, speech_started, short_pause, speech_ended, discarded };

class Endpointer {
 public:
  explicit Endpointer(const EndpointerOptions& options = {});

  // Feeds samples; returns the first event of the frames consumed so far. Callers feed one
  // frame at a time (frame_samples()) so an event belongs to a known frame.
  EndpointEvent feed_frame(std::span<const std::int16_t> frame);

  bool in_speech() const { return in_speech_; }
  std::size_t frame_samples() const { return frame_samples_; }
  // Stream positions in samples since construction/reset.
  std::uint64_t speech_start_sample() const { return speech_start_; }
  std::uint64_t speech_end_sample() const { return last_loud_end_; }  // end of the last loud frame
  std::uint64_t position() const { return position_; }
  double noise_floor_db() const { return floor_db_; }
  // Forces the end of speech in progress (end of a file, push-to-talk release).
  void reset();

 private:
  EndpointerOptions options_;
  std::size_t frame_samples_;
  int start_frames_, start_window_frames_, short_pause_frames_, long_pause_frames_, max_frames_, min_frames_;
  double floor_db_ = -60;
  bool floor_known_ = false;
  bool in_speech_ = false;
  bool short_pause_sent_ = false;
  int recent_loud_ = 0;          // loud frames within the start window (a shift register below)
  std::uint64_t loud_bits_ = 0;  // last start_window frames, 1 = loud
  int quiet_run_ = 0;
  int speech_frames_ = 0;
  std::uint64_t speech_start_ = 0;
  std::uint64_t last_loud_end_ = 0;
  std::uint64_t position_ = 0;
};

// Level of a frame in dB re full scale (mean square), -120 for digital silence.
double frame_level_db(std::span<const std::int16_t> frame);

// Whether a window (about 30 ms at 16 kHz) is voiced: its normalised autocorrelation peaks above
// 0.5 at a pitch period of 2.5..16 ms (60..400 Hz). Vowels are; hiss, clicks and fans are not.
bool window_is_voiced(std::span<const std::int16_t> window, int sample_rate = 16000);

}  // namespace beckon::speech
