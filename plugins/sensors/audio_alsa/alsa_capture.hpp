// One capture stream on an ALSA PCM device (alsa-lib, Debian: libasound2-dev). alsa-lib's headers
// stay in alsa_capture.cpp: nothing here includes them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace audio_alsa {

struct CaptureSettings {
  std::string device;  // ALSA PCM name: default, hw:1,0, plughw:CARD=Array, pulse, null, ...
  std::uint32_t rate = 16000;  // frames per second
  std::uint16_t channels = 1;
  bool resample = true;              // let alsa-lib convert the rate when the device cannot
  std::uint32_t buffer_us = 100000;  // ALSA ring buffer; a period is a quarter of it
};

// Interleaved signed 16-bit little-endian capture, opened non-blocking so that no call waits
// longer than its timeout: the capture thread can always notice a stop request. Not thread-safe:
// one thread at a time (the capture thread while it runs, the controlling thread otherwise).
class CaptureDevice {
 public:
  // Opens `device` for capture and sets the format. Throws std::runtime_error naming the plugin,
  // the device and the cause (no such device, busy, rate or channel count not supported, ...).
  explicit CaptureDevice(const CaptureSettings& settings);
  ~CaptureDevice();
  CaptureDevice(const CaptureDevice&) = delete;
  CaptureDevice& operator=(const CaptureDevice&) = delete;

  // Up to `frames` frames into `out` (frames x channels samples) without blocking: the count
  // read, or a negative errno: -EAGAIN nothing captured yet, -EPIPE overrun, -ESTRPIPE
  // suspended; anything else means the device is gone or broken. Starts a prepared stream.
  long read(std::int16_t* out, std::size_t frames);
  // Until frames can be read, an error, or timeout_ms: 1 ready, 0 timed out, negative errno.
  int wait(int timeout_ms);
  // After an overrun (-EPIPE): prepares the stream again; the next read restarts it.
  int recover_overrun(int err);
  // After a suspend (-ESTRPIPE): -EAGAIN while the hardware is still suspended.
  int resume();
  int prepare();
  // Stops capturing and discards what is buffered; prepare() before reading again.
  int drop();
  // Frames captured but not read yet (0 when the device cannot tell).
  std::size_t waiting();

  std::size_t buffer_frames() const { return buffer_frames_; }
  std::size_t period_frames() const { return period_frames_; }
  const std::string& device() const { return device_; }
  // alsa-lib's text for an error code.
  std::string describe(int err) const;

  struct Pcm;  // the open snd_pcm_t (alsa_capture.cpp)

 private:
  std::string params_problem(const CaptureSettings& settings) const;

  std::unique_ptr<Pcm> pcm_;
  std::string device_;
  std::size_t buffer_frames_ = 0;
  std::size_t period_frames_ = 0;
};

}  // namespace audio_alsa
