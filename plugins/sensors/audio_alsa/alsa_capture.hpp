// One capture stream on an ALSA PCM device, through libasound.so.2 loaded at run time. Nothing of
// alsa-lib shows here: its declarations stay in alsa_capture.cpp (see there for why).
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
  // Loads alsa-lib, opens `device` for capture and sets the format. Throws std::runtime_error
  // naming the plugin, the device and the cause (no library, no such device, busy, rate or
  // channel count not supported, ...).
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

  struct Library;  // alsa-lib, loaded (alsa_capture.cpp)
  struct Pcm;      // snd_pcm_t, never defined here: only pointers to it exist

 private:
  struct Closer {
    std::shared_ptr<const Library> alsa;  // kept loaded until the stream is closed
    void operator()(Pcm* pcm) const;      // snd_pcm_close
  };

  std::string params_problem(const CaptureSettings& settings) const;

  std::shared_ptr<const Library> alsa_;
  std::unique_ptr<Pcm, Closer> pcm_;
  std::string device_;
  std::size_t buffer_frames_ = 0;
  std::size_t period_frames_ = 0;
};

}  // namespace audio_alsa
