// audio.alsa: a live microphone. Captures interleaved PCM16 from an ALSA capture device on its own
// thread and publishes it as AudioChunk messages the way audio.file plays files, so recognisers
// and localisers take either source unchanged. Every channel is carried as captured (a Kinect's
// four microphones are four channels).
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

#include "alsa_capture.hpp"
#include "beckon/audio/audio.hpp"
#include "beckon/plugin.hpp"

namespace {

using audio_alsa::CaptureDevice;
using audio_alsa::CaptureSettings;
using SteadyClock = std::chrono::steady_clock;
using std::chrono::duration_cast;
using std::chrono::nanoseconds;

constexpr int kWaitMs = 50;  // longest one wait for data: how soon a stalled device sees a stop
constexpr auto kResumeRetry = std::chrono::milliseconds(100);  // while the hardware is suspended
constexpr auto kOverrunLogInterval = std::chrono::seconds(1);  // at most one warning a second
constexpr std::int64_t kStampSmoothing = 16;  // reads over which a stamp correction is spread

// Exact for any length (no overflow of frames * 1e9).
std::int64_t frames_to_ns(std::uint64_t frames, std::uint32_t rate) {
  constexpr std::int64_t kNsPerS = 1'000'000'000;
  return static_cast<std::int64_t>(frames / rate) * kNsPerS +
         static_cast<std::int64_t>(frames % rate) * kNsPerS / static_cast<std::int64_t>(rate);
}

// Sleeps that a stop request cuts short.
class StopSleeper {
 public:
  // False when stop was requested, before or during the sleep.
  bool sleep_until(const std::stop_token& stop, SteadyClock::time_point until) {
    std::unique_lock lock(mutex_);
    cv_.wait_until(lock, stop, until, [] { return false; });
    return !stop.stop_requested();
  }

 private:
  std::mutex mutex_;
  std::condition_variable_any cv_;
};

// Holds a device that delivers faster than real time (alsa-lib's null PCM, or anything built on
// it) to its nominal rate on the steady clock, so that it behaves like a silent microphone. A
// real device is never more than about a period ahead: reading empties it (EAGAIN) every period,
// which re-anchors the comparison, so its own clock, which drifts from the host's by some ppm,
// is never fought.
class Pacer {
 public:
  Pacer(std::uint32_t rate, std::int64_t tolerance_ns) : rate_(rate), tolerance_ns_(tolerance_ns) {}

  // Count frames from now on (capture started, or restarted after an overrun).
  void restart(SteadyClock::time_point now) {
    anchor_ = now;
    frames_ = 0;
  }
  // The device ran dry: its hardware paces it.
  void caught_up(SteadyClock::time_point now) {
    restart(now);
    pacing_ = false;
  }
  // Frames were read; true when this finds the device ahead of real time (pacing starts).
  bool advance(std::size_t frames, SteadyClock::time_point now) {
    frames_ += frames;
    if (pacing_) return false;
    const std::int64_t elapsed = duration_cast<nanoseconds>(now - anchor_).count();
    pacing_ = frames_to_ns(frames_, rate_) - elapsed > tolerance_ns_;
    return pacing_;
  }
  // When pacing: the time the next read is due.
  std::optional<SteadyClock::time_point> due() const {
    if (!pacing_) return std::nullopt;
    return anchor_ + nanoseconds(frames_to_ns(frames_, rate_));
  }

 private:
  std::uint32_t rate_;
  std::int64_t tolerance_ns_;
  SteadyClock::time_point anchor_ = SteadyClock::now();
  std::uint64_t frames_ = 0;  // read since anchor_
  bool pacing_ = false;
};

// Host time of captured frames. A read gives an estimate for its first frame: now, less what is
// still buffered, less what was just read. The estimates of a real device jitter by up to a
// period (many move their position a period at a time), so they are smoothed onto the frame
// count; a gap larger than the buffer (start, overrun, a step of the wall clock) re-anchors.
class FrameClock {
 public:
  FrameClock(std::uint32_t rate, std::int64_t resync_ns) : rate_(rate), resync_ns_(resync_ns) {}

  void resync() { valid_ = false; }

  std::int64_t first_frame(std::int64_t now, std::size_t waiting, std::size_t frames) {
    const std::int64_t duration = frames_to_ns(frames, rate_);
    const std::int64_t estimate = now - frames_to_ns(waiting, rate_) - duration;
    if (!valid_ || std::llabs(estimate - next_) > resync_ns_) {
      next_ = estimate;
      valid_ = true;
    } else {
      // Never back by more than half a read, so stamps keep increasing.
      next_ += std::max((estimate - next_) / kStampSmoothing, -duration / 2);
    }
    const std::int64_t first = next_;
    next_ += duration;
    return first;
  }
  // Host time of the next frame to be read.
  std::int64_t next(std::int64_t now) const { return valid_ ? next_ : now; }

 private:
  std::uint32_t rate_;
  std::int64_t resync_ns_;
  std::int64_t next_ = 0;
  bool valid_ = false;
};

}  // namespace

class AudioAlsa : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    namespace audio = beckon::audio;
    return {
        .name = "audio.alsa",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Live microphone: captures an ALSA capture device (sound card, USB or Kinect "
            "microphone "
            "array, PulseAudio through 'pulse') as a stream of interleaved PCM16 audio chunks; "
            "every "
            "channel is carried unchanged.",
        .license = "Apache-2.0",
        .params =
            {Param::string("device", "",
                           "ALSA capture device: default, hw:CARD=Array,DEV=0, plughw:1,0, pulse, "
                           "dsnoop:..., null (silence) or a name from asound.conf; `arecord -L` "
                           "lists them")
                 .required(beckon::Json("null")),
             Param::integer("rate", 16000, "sample rate to capture at")
                 .range(audio::kMinSampleRate, audio::kMaxSampleRate)
                 .unit("Hz"),
             Param::integer("channels", 1, "channels to capture (all of an array's microphones)")
                 .range(1, 64),
             Param::real("chunk_ms", 20.0, "duration of one chunk").range(1, 1000).unit("ms"),
             Param::real("buffer_ms", 100.0,
                         "ALSA buffer (a period is a quarter of it): longer survives longer stalls "
                         "without overruns")
                 .range(10, 2000)
                 .unit("ms"),
             Param::boolean(
                 "resample", true,
                 "let alsa-lib convert the rate when the device cannot capture at 'rate' "
                 "(plug devices: default, plughw:..., pulse)")},
        .topics = {beckon::writes<beckon_msg_AudioChunk>(
            "audio", "beckon/audio", beckon::Qos::sensor,
            "interleaved PCM16 chunks as captured; end_of_stream on the last before deactivate")}};
  }

  void on_configure() override {
    CaptureSettings settings;
    settings.device = param<std::string>("device");
    settings.rate = param<std::uint32_t>("rate");
    settings.channels = param<std::uint16_t>("channels");
    settings.resample = param<bool>("resample");
    settings.buffer_us = static_cast<std::uint32_t>(std::lround(param<double>("buffer_ms") * 1000));
    if (settings.device.empty())
      throw std::runtime_error("audio.alsa: 'device' is empty (default, hw:1,0, pulse, ...)");
    device_ = std::make_unique<CaptureDevice>(settings);  // throws naming device and cause
    settings_ = settings;
    const double chunk_ms = param<double>("chunk_ms");
    chunk_frames_ = std::max<std::size_t>(1, std::lround(chunk_ms * settings.rate / 1000.0));
    audio_ = publisher<beckon_msg_AudioChunk>("audio");
    sequence_ = 0;
    overruns_ = 0;
    warn_if_not_wall_clock();
    log_info("capture device '", settings.device, "': ", settings.rate, " Hz, ", settings.channels,
             " channel(s), chunks of ", chunk_frames_, " frames; ALSA buffer ",
             device_->buffer_frames(), " frames, period ", device_->period_frames());
  }

  void on_activate() override {
    active_ = true;
    ++activation_;
    publish_failed_ = false;
    capture_ = std::jthread(
        [this, activation = activation_](std::stop_token stop) { capture(stop, activation); });
  }

  void on_deactivate() override {
    stop_capture();
    // Ready for the next activate: what is buffered now would be stale by then.
    if (!device_) return;
    device_->drop();
    if (const int rc = device_->prepare(); rc < 0)
      log_warn("cannot prepare '", settings_.device, "' again: ", device_->describe(rc));
    log_info("stopped after ", sequence_, " chunk(s) since configure, ", overruns_, " overrun(s)");
  }

  void on_cleanup() override { release(); }
  void on_shutdown() override { release(); }
  bool on_error() override {
    release();
    return true;
  }

 private:
  // Runs on the capture thread until stop is requested or the device fails. It touches only the
  // device, the writer (DDS writes are thread-safe) and what configure set; a failure goes to the
  // executor with post(), so the host runs error processing for this instance.
  void capture(const std::stop_token& stop, std::uint64_t activation) {
    CaptureDevice& device = *device_;
    const std::uint32_t rate = settings_.rate;
    const std::size_t channels = settings_.channels;
    const std::int64_t buffer_ns = std::int64_t{settings_.buffer_us} * 1000;
    std::vector<std::int16_t> chunk(chunk_frames_ * channels);
    std::size_t filled = 0;  // frames in chunk
    std::int64_t chunk_stamp = 0;
    FrameClock clock(rate, buffer_ns);
    Pacer pacer(rate, buffer_ns);
    StopSleeper sleeper;
    std::optional<SteadyClock::time_point> last_overrun_log;
    std::string failure;
    pacer.restart(SteadyClock::now());

    while (!stop.stop_requested()) {
      if (const auto due = pacer.due(); due && !sleeper.sleep_until(stop, *due)) break;
      const long got = device.read(chunk.data() + filled * channels, chunk_frames_ - filled);
      if (got > 0) {
        const auto frames = static_cast<std::size_t>(got);
        const std::size_t waiting = device.waiting();
        const std::int64_t first = clock.first_frame(now_ns(), waiting, frames);
        if (filled == 0) chunk_stamp = first;
        filled += frames;
        if (pacer.advance(frames, SteadyClock::now())) {
          log_info("'", device.device(), "' delivers faster than real time (a software device ",
                   "such as null): pacing it at ", rate, " Hz on the host clock");
          clock.resync();  // its stamps so far came from a burst, not from real time
        }
        if (filled == chunk_frames_) {
          publish(chunk, filled, chunk_stamp, false);
          filled = 0;
        }
        continue;
      }
      int err = static_cast<int>(got);
      if (err == -EAGAIN) {
        pacer.caught_up(SteadyClock::now());
        err = device.wait(kWaitMs);  // 1 ready, 0 timed out: read again either way
        if (err >= 0) continue;
      }
      if (err == 0 || err == -EINTR || err == -EAGAIN) continue;
      if (err == -EPIPE || err == -ESTRPIPE) {
        // Audio was lost: the chunk so far goes out as it is, the next one starts after the gap.
        if (filled > 0) publish(chunk, filled, chunk_stamp, false);
        filled = 0;
        clock.resync();
        const bool ok =
            err == -EPIPE ? overrun(device, err, last_overrun_log) : resume(device, stop, sleeper);
        pacer.restart(SteadyClock::now());
        if (ok) continue;
      }
      failure = "audio.alsa: capture from '" + device.device() +
                "' failed: " + device.describe(err) +
                (err == -ENODEV ? " (device unplugged?)" : "");
      break;
    }
    // The stream ends here, so a recogniser can finish the utterance it is in.
    publish(chunk, filled, filled > 0 ? chunk_stamp : clock.next(now_ns()), true);
    if (!failure.empty())
      post([this, activation, failure] {
        if (active_ && activation == activation_) throw std::runtime_error(failure);
      });
  }

  // Capture thread. False when the stream cannot be prepared again.
  bool overrun(CaptureDevice& device, int err, std::optional<SteadyClock::time_point>& last_log) {
    ++overruns_;
    const auto now = SteadyClock::now();
    if (!last_log || now - *last_log >= kOverrunLogInterval) {
      log_warn("overrun on '", device.device(), "' (", overruns_, " so far): the capture ",
               "thread fell behind and audio was lost; a larger buffer_ms helps");
      last_log = now;
    }
    return device.recover_overrun(err) >= 0;
  }

  // Capture thread, after a system suspend: resume the stream, or prepare it afresh when the
  // hardware cannot resume; waits for the hardware in steps a stop request interrupts.
  static bool resume(CaptureDevice& device, const std::stop_token& stop, StopSleeper& sleeper) {
    while (true) {
      const int rc = device.resume();
      if (rc != -EAGAIN) return rc >= 0 || device.prepare() >= 0;
      if (!sleeper.sleep_until(stop, SteadyClock::now() + kResumeRetry)) return true;
    }
  }

  // Capture thread.
  void publish(const std::vector<std::int16_t>& chunk, std::size_t frames, std::int64_t stamp_ns,
               bool end_of_stream) {
    beckon::Sample<beckon_msg_AudioChunk> msg;
    beckon::set_stamp(msg->header, std::max<std::int64_t>(0, stamp_ns), "");
    msg->sample_rate = settings_.rate;
    msg->channels = settings_.channels;
    const std::size_t count = frames * settings_.channels;
    if (count > 0) {
      auto& seq = msg->samples;
      seq._buffer = static_cast<std::int16_t*>(dds_alloc(sizeof(std::int16_t) * count));
      seq._maximum = seq._length = static_cast<std::uint32_t>(count);
      seq._release = true;
      std::copy_n(chunk.begin(), count, seq._buffer);
    }
    msg->sequence = sequence_++;
    beckon::assign(msg->source, name());
    msg->end_of_stream = end_of_stream;
    beckon::assign(msg->utterance_id, settings_.device);
    if (!audio_.publish(*msg) && !publish_failed_) {
      log_warn("could not publish an audio chunk (further failures are not logged)");
      publish_failed_ = true;
    }
  }

  // Stamps are host time. Under `clock: replay` that is virtual time, which says nothing about
  // when a live device heard something; the host does not tell its clock mode, but only the
  // replay clock can be far from the wall clock.
  void warn_if_not_wall_clock() const {
    const std::int64_t wall =
        duration_cast<nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
    constexpr std::int64_t kMinuteNs = 60'000'000'000;
    if (std::llabs(now_ns() - wall) > kMinuteNs)
      log_warn("the host clock is not the wall clock (clock: replay?): chunks are stamped with ",
               "it, so their stamps say nothing about when the sound was captured; run live ",
               "devices under clock: realtime");
  }

  void stop_capture() {
    if (capture_.joinable()) {
      capture_.request_stop();
      capture_.join();
    }
    active_ = false;
  }

  void release() {
    stop_capture();
    device_.reset();
  }

  CaptureSettings settings_;
  std::size_t chunk_frames_ = 320;
  std::unique_ptr<CaptureDevice> device_;  // open from configure to cleanup
  beckon::Publisher<beckon_msg_AudioChunk> audio_;
  bool active_ = false;           // executor thread
  std::uint64_t activation_ = 0;  // executor thread: a failure posted by an older thread is stale
  std::uint64_t sequence_ = 0;    // chunks since configure; the capture thread's while it runs
  std::uint64_t overruns_ = 0;    // since configure; likewise
  bool publish_failed_ = false;   // capture thread while it runs
  std::jthread capture_;          // last: stopped and joined before anything it uses is destroyed
};

BECKON_PLUGIN(AudioAlsa)
