// ALSA capture with alsa-lib (include/pcm.h, include/error.h).
#include "alsa_capture.hpp"

#include <alsa/asoundlib.h>

#include <cerrno>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace audio_alsa {
namespace {

bool sound_cards_present() {
  std::error_code ec;
  return std::filesystem::exists("/dev/snd", ec);
}

// What to try when snd_pcm_open fails.
std::string open_hint(int err) {
  const std::string no_cards =
      sound_cards_present() ? "" : "this machine has no sound card, /dev/snd is missing; ";
  switch (-err) {
    case ENOENT:
      return " (" + no_cards + "unknown device name or missing card; `arecord -L` lists devices)";
    case EINVAL:
    case ENODEV:
    case ENXIO:
      return " (" + no_cards + "no such card or device; `arecord -l` lists the cards)";
    case EBUSY:
      return " (another program is capturing from it; 'default' or a dsnoop device shares a card)";
    case EACCES:
    case EPERM:
      return " (permission denied: is the user in the 'audio' group?)";
    default:
      return "";
  }
}

std::string range_text(unsigned lo, unsigned hi, const char* unit) {
  return lo == hi ? std::to_string(lo) + unit + " only"
                  : std::to_string(lo) + ".." + std::to_string(hi) + unit;
}

struct HwParamsFree {
  void operator()(snd_pcm_hw_params_t* hw) const { snd_pcm_hw_params_free(hw); }
};

}  // namespace

// The open stream, closed with it.
struct CaptureDevice::Pcm {
  snd_pcm_t* pcm = nullptr;
  Pcm() = default;
  Pcm(const Pcm&) = delete;
  Pcm& operator=(const Pcm&) = delete;
  ~Pcm() {
    if (pcm) snd_pcm_close(pcm);
  }
};

CaptureDevice::CaptureDevice(const CaptureSettings& settings) : pcm_(std::make_unique<Pcm>()), device_(settings.device) {
  // Non-blocking: a busy device fails at once instead of waiting, and no read waits for data.
  const int opened = snd_pcm_open(&pcm_->pcm, device_.c_str(), SND_PCM_STREAM_CAPTURE, SND_PCM_NONBLOCK);
  if (opened < 0) {
    pcm_->pcm = nullptr;
    throw std::runtime_error("audio.alsa: cannot open capture device '" + device_ + "': " + describe(opened) +
                             open_hint(opened));
  }
  const int set = snd_pcm_set_params(pcm_->pcm, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, settings.channels,
                                     settings.rate, settings.resample ? 1 : 0, settings.buffer_us);
  if (set < 0) {
    const std::string problem = params_problem(settings);
    throw std::runtime_error("audio.alsa: capture device '" + device_ + "' cannot record " +
                             std::to_string(settings.channels) + " channel(s) of 16-bit PCM at " +
                             std::to_string(settings.rate) + " Hz: " + (problem.empty() ? describe(set) : problem));
  }
  snd_pcm_uframes_t buffer = 0;
  snd_pcm_uframes_t period = 0;
  if (snd_pcm_get_params(pcm_->pcm, &buffer, &period) == 0) {
    buffer_frames_ = buffer;
    period_frames_ = period;
  }
}

CaptureDevice::~CaptureDevice() = default;

// Which of format, channels and rate the device refuses, with what it offers; empty when none
// (snd_pcm_set_params failed for another reason, e.g. the buffer size).
std::string CaptureDevice::params_problem(const CaptureSettings& settings) const {
  snd_pcm_hw_params_t* raw = nullptr;
  if (snd_pcm_hw_params_malloc(&raw) < 0) return "";
  const std::unique_ptr<snd_pcm_hw_params_t, HwParamsFree> hw(raw);
  snd_pcm_t* const pcm = pcm_->pcm;
  if (snd_pcm_hw_params_any(pcm, hw.get()) < 0) return "";
  if (snd_pcm_hw_params_test_access(pcm, hw.get(), SND_PCM_ACCESS_RW_INTERLEAVED) != 0)
    return "it offers no interleaved read access (its plughw: or plug: device converts)";
  if (snd_pcm_hw_params_test_format(pcm, hw.get(), SND_PCM_FORMAT_S16_LE) != 0)
    return "it has no 16-bit (S16_LE) format (its plughw: device converts)";
  unsigned lo = 0;
  unsigned hi = 0;
  if (snd_pcm_hw_params_test_channels(pcm, hw.get(), settings.channels) != 0) {
    if (snd_pcm_hw_params_get_channels_min(hw.get(), &lo) < 0 || snd_pcm_hw_params_get_channels_max(hw.get(), &hi) < 0)
      return "it does not offer " + std::to_string(settings.channels) + " channel(s)";
    return "it offers " + range_text(lo, hi, " channel(s)");
  }
  snd_pcm_hw_params_set_rate_resample(pcm, hw.get(), settings.resample ? 1 : 0);
  if (snd_pcm_hw_params_test_rate(pcm, hw.get(), settings.rate, 0) != 0) {
    const std::string convert = settings.resample ? "" : "; resample: true lets alsa-lib convert on plug devices";
    int lo_dir = 0;
    int hi_dir = 0;
    if (snd_pcm_hw_params_get_rate_min(hw.get(), &lo, &lo_dir) < 0 || snd_pcm_hw_params_get_rate_max(hw.get(), &hi, &hi_dir) < 0)
      return "it does not record at " + std::to_string(settings.rate) + " Hz" + convert;
    // dir != 0: the bound is open (just above lo, just below hi), so the whole rates are inside.
    if (lo_dir > 0) ++lo;
    if (hi_dir < 0 && hi > lo) --hi;
    return "it records at " + range_text(lo, hi, " Hz") + convert;
  }
  return "";
}

long CaptureDevice::read(std::int16_t* out, std::size_t frames) { return snd_pcm_readi(pcm_->pcm, out, frames); }

int CaptureDevice::wait(int timeout_ms) { return snd_pcm_wait(pcm_->pcm, timeout_ms); }

int CaptureDevice::recover_overrun(int err) {
  return snd_pcm_recover(pcm_->pcm, err, 1);  // silent: the plugin logs it
}

int CaptureDevice::resume() { return snd_pcm_resume(pcm_->pcm); }
int CaptureDevice::prepare() { return snd_pcm_prepare(pcm_->pcm); }
int CaptureDevice::drop() { return snd_pcm_drop(pcm_->pcm); }

std::size_t CaptureDevice::waiting() {
  snd_pcm_sframes_t delay = 0;
  if (snd_pcm_delay(pcm_->pcm, &delay) < 0 || delay < 0) return 0;
  return static_cast<std::size_t>(delay);
}

std::string CaptureDevice::describe(int err) const {
  const char* text = snd_strerror(err);
  return text ? text : "error " + std::to_string(err);
}

}  // namespace audio_alsa
