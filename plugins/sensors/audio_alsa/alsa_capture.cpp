// ALSA capture through libasound.so.2 loaded with dlopen.
//
// Why no #include <alsa/asoundlib.h>: alsa-lib's headers come with libasound2-dev, which is not a
// build dependency of beckon (adding one needs approval), while the runtime library is on every
// Linux system with sound (Debian: libasound2, which espeak-ng pulls in). So this file declares
// the few functions it calls, as alsa-lib's include/pcm.h and include/error.h document them, and
// looks them up at run time. These declarations are alsa-lib's stable ABI: the soname has been
// libasound.so.2 since alsa-lib 1.0 (2004), so the enum values and signatures below cannot change
// without a new soname. They stay private to this file.
#include "alsa_capture.hpp"

#include <dlfcn.h>

#include <cerrno>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace audio_alsa {
namespace {

constexpr const char* kLibrary = "libasound.so.2";

// --- alsa-lib ABI (include/pcm.h) ------------------------------------------------------------
using Pcm = CaptureDevice::Pcm;  // snd_pcm_t
struct HwParams;                 // snd_pcm_hw_params_t, opaque
using SFrames = long;            // snd_pcm_sframes_t
using UFrames = unsigned long;   // snd_pcm_uframes_t
// C enums of these ranges are passed as int.
constexpr int kStreamCapture = 1;        // SND_PCM_STREAM_CAPTURE
constexpr int kFormatS16Le = 2;          // SND_PCM_FORMAT_S16_LE
constexpr int kAccessRwInterleaved = 3;  // SND_PCM_ACCESS_RW_INTERLEAVED
constexpr int kOpenNonblock = 0x1;       // SND_PCM_NONBLOCK
// The hw_params getters exist in two versions; this one takes pointers (the header's since 0.9).
constexpr const char* kHwParamsVersion = "ALSA_0.9.0rc4";

using OpenFn = int (*)(Pcm**, const char* name, int stream, int mode);
using PcmFn = int (*)(Pcm*);
using SetParamsFn = int (*)(Pcm*, int format, int access, unsigned channels, unsigned rate,
                            int soft_resample, unsigned latency_us);
using GetParamsFn = int (*)(Pcm*, UFrames* buffer_size, UFrames* period_size);
using ReadiFn = SFrames (*)(Pcm*, void* buffer, UFrames frames);
using WaitFn = int (*)(Pcm*, int timeout_ms);
using RecoverFn = int (*)(Pcm*, int err, int silent);
using DelayFn = int (*)(Pcm*, SFrames* delay);
using StrerrorFn = const char* (*)(int err);
using HwMallocFn = int (*)(HwParams**);
using HwFreeFn = void (*)(HwParams*);
using HwAnyFn = int (*)(Pcm*, HwParams*);
using HwTestIntFn = int (*)(Pcm*, HwParams*, int value);        // test_access, test_format
using HwUnsignedFn = int (*)(Pcm*, HwParams*, unsigned value);  // test_channels, set_rate_resample
using HwTestRateFn = int (*)(Pcm*, HwParams*, unsigned rate, int dir);
using HwGetChannelsFn = int (*)(const HwParams*, unsigned* value);
using HwGetRateFn = int (*)(const HwParams*, unsigned* value, int* dir);

struct DlClose {
  void operator()(void* handle) const { dlclose(handle); }
};
using DlHandle = std::unique_ptr<void, DlClose>;

DlHandle load_library() {
  // RTLD_NODELETE: alsa-lib keeps process-wide state (its parsed configuration, the plugin
  // modules it loaded, such as pulse) that other users in this process may share; closing our
  // handle must never unmap it under them.
  void* handle = dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
  if (!handle) {
    const char* why = dlerror();
    throw std::runtime_error(std::string("audio.alsa: cannot load the ALSA library ") + kLibrary +
                             " (" + (why ? why : "unknown error") +
                             "); install it (Debian/Ubuntu: libasound2)");
  }
  return DlHandle(handle);
}

template <class Fn>
Fn resolve(void* handle, const char* name, const char* version = nullptr) {
  void* symbol = version ? dlvsym(handle, name, version) : dlsym(handle, name);
  if (!symbol)
    throw std::runtime_error(std::string("audio.alsa: ") + kLibrary + " has no " + name +
                             (version ? std::string("@") + version : std::string()) +
                             " (alsa-lib too old or not alsa-lib?)");
  return reinterpret_cast<Fn>(symbol);
}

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

}  // namespace

// alsa-lib, loaded, with the functions this plugin calls. Immutable once made.
struct CaptureDevice::Library {
  const DlHandle handle = load_library();
  void* const h = handle.get();
  const OpenFn pcm_open = resolve<OpenFn>(h, "snd_pcm_open");
  const PcmFn pcm_close = resolve<PcmFn>(h, "snd_pcm_close");
  const SetParamsFn pcm_set_params = resolve<SetParamsFn>(h, "snd_pcm_set_params");
  const GetParamsFn pcm_get_params = resolve<GetParamsFn>(h, "snd_pcm_get_params");
  const ReadiFn pcm_readi = resolve<ReadiFn>(h, "snd_pcm_readi");
  const WaitFn pcm_wait = resolve<WaitFn>(h, "snd_pcm_wait");
  const RecoverFn pcm_recover = resolve<RecoverFn>(h, "snd_pcm_recover");
  const PcmFn pcm_resume = resolve<PcmFn>(h, "snd_pcm_resume");
  const PcmFn pcm_prepare = resolve<PcmFn>(h, "snd_pcm_prepare");
  const PcmFn pcm_drop = resolve<PcmFn>(h, "snd_pcm_drop");
  const DelayFn pcm_delay = resolve<DelayFn>(h, "snd_pcm_delay");
  const StrerrorFn str_error = resolve<StrerrorFn>(h, "snd_strerror");
  // Only to explain a format the device refuses.
  const HwMallocFn hw_malloc = resolve<HwMallocFn>(h, "snd_pcm_hw_params_malloc");
  const HwFreeFn hw_free = resolve<HwFreeFn>(h, "snd_pcm_hw_params_free");
  const HwAnyFn hw_any = resolve<HwAnyFn>(h, "snd_pcm_hw_params_any");
  const HwTestIntFn hw_test_access = resolve<HwTestIntFn>(h, "snd_pcm_hw_params_test_access");
  const HwTestIntFn hw_test_format = resolve<HwTestIntFn>(h, "snd_pcm_hw_params_test_format");
  const HwUnsignedFn hw_test_channels = resolve<HwUnsignedFn>(h, "snd_pcm_hw_params_test_channels");
  const HwUnsignedFn hw_set_rate_resample =
      resolve<HwUnsignedFn>(h, "snd_pcm_hw_params_set_rate_resample");
  const HwTestRateFn hw_test_rate = resolve<HwTestRateFn>(h, "snd_pcm_hw_params_test_rate");
  const HwGetChannelsFn hw_channels_min =
      resolve<HwGetChannelsFn>(h, "snd_pcm_hw_params_get_channels_min", kHwParamsVersion);
  const HwGetChannelsFn hw_channels_max =
      resolve<HwGetChannelsFn>(h, "snd_pcm_hw_params_get_channels_max", kHwParamsVersion);
  const HwGetRateFn hw_rate_min =
      resolve<HwGetRateFn>(h, "snd_pcm_hw_params_get_rate_min", kHwParamsVersion);
  const HwGetRateFn hw_rate_max =
      resolve<HwGetRateFn>(h, "snd_pcm_hw_params_get_rate_max", kHwParamsVersion);
};

void CaptureDevice::Closer::operator()(Pcm* pcm) const { alsa->pcm_close(pcm); }

CaptureDevice::CaptureDevice(const CaptureSettings& settings)
    : alsa_(std::make_shared<const Library>()), device_(settings.device) {
  Pcm* raw = nullptr;
  // Non-blocking: a busy device fails at once instead of waiting, and no read waits for data.
  const int opened = alsa_->pcm_open(&raw, device_.c_str(), kStreamCapture, kOpenNonblock);
  if (opened < 0)
    throw std::runtime_error("audio.alsa: cannot open capture device '" + device_ +
                             "': " + describe(opened) + open_hint(opened));
  pcm_ = std::unique_ptr<Pcm, Closer>(raw, Closer{alsa_});

  const int set =
      alsa_->pcm_set_params(pcm_.get(), kFormatS16Le, kAccessRwInterleaved, settings.channels,
                            settings.rate, settings.resample ? 1 : 0, settings.buffer_us);
  if (set < 0) {
    const std::string problem = params_problem(settings);
    throw std::runtime_error("audio.alsa: capture device '" + device_ + "' cannot record " +
                             std::to_string(settings.channels) + " channel(s) of 16-bit PCM at " +
                             std::to_string(settings.rate) +
                             " Hz: " + (problem.empty() ? describe(set) : problem));
  }
  UFrames buffer = 0;
  UFrames period = 0;
  if (alsa_->pcm_get_params(pcm_.get(), &buffer, &period) == 0) {
    buffer_frames_ = buffer;
    period_frames_ = period;
  }
}

CaptureDevice::~CaptureDevice() = default;

// Which of format, channels and rate the device refuses, with what it offers; empty when none
// (snd_pcm_set_params failed for another reason, e.g. the buffer size).
std::string CaptureDevice::params_problem(const CaptureSettings& settings) const {
  HwParams* raw = nullptr;
  if (alsa_->hw_malloc(&raw) < 0) return "";
  const std::unique_ptr<HwParams, HwFreeFn> hw(raw, alsa_->hw_free);
  Pcm* const pcm = pcm_.get();
  if (alsa_->hw_any(pcm, hw.get()) < 0) return "";
  if (alsa_->hw_test_access(pcm, hw.get(), kAccessRwInterleaved) != 0)
    return "it offers no interleaved read access (its plughw: or plug: device converts)";
  if (alsa_->hw_test_format(pcm, hw.get(), kFormatS16Le) != 0)
    return "it has no 16-bit (S16_LE) format (its plughw: device converts)";
  unsigned lo = 0;
  unsigned hi = 0;
  if (alsa_->hw_test_channels(pcm, hw.get(), settings.channels) != 0) {
    if (alsa_->hw_channels_min(hw.get(), &lo) < 0 || alsa_->hw_channels_max(hw.get(), &hi) < 0)
      return "it does not offer " + std::to_string(settings.channels) + " channel(s)";
    return "it offers " + range_text(lo, hi, " channel(s)");
  }
  alsa_->hw_set_rate_resample(pcm, hw.get(), settings.resample ? 1 : 0);
  if (alsa_->hw_test_rate(pcm, hw.get(), settings.rate, 0) != 0) {
    const std::string convert =
        settings.resample ? "" : "; resample: true lets alsa-lib convert on plug devices";
    int lo_dir = 0;
    int hi_dir = 0;
    if (alsa_->hw_rate_min(hw.get(), &lo, &lo_dir) < 0 ||
        alsa_->hw_rate_max(hw.get(), &hi, &hi_dir) < 0)
      return "it does not record at " + std::to_string(settings.rate) + " Hz" + convert;
    // dir != 0: the bound is open (just above lo, just below hi), so the whole rates are inside.
    if (lo_dir > 0) ++lo;
    if (hi_dir < 0 && hi > lo) --hi;
    return "it records at " + range_text(lo, hi, " Hz") + convert;
  }
  return "";
}

long CaptureDevice::read(std::int16_t* out, std::size_t frames) {
  return alsa_->pcm_readi(pcm_.get(), out, frames);
}

int CaptureDevice::wait(int timeout_ms) { return alsa_->pcm_wait(pcm_.get(), timeout_ms); }

int CaptureDevice::recover_overrun(int err) {
  return alsa_->pcm_recover(pcm_.get(), err, 1);  // silent: the plugin logs it
}

int CaptureDevice::resume() { return alsa_->pcm_resume(pcm_.get()); }
int CaptureDevice::prepare() { return alsa_->pcm_prepare(pcm_.get()); }
int CaptureDevice::drop() { return alsa_->pcm_drop(pcm_.get()); }

std::size_t CaptureDevice::waiting() {
  SFrames delay = 0;
  if (alsa_->pcm_delay(pcm_.get(), &delay) < 0 || delay < 0) return 0;
  return static_cast<std::size_t>(delay);
}

std::string CaptureDevice::describe(int err) const {
  const char* text = alsa_->str_error(err);
  return text ? text : "error " + std::to_string(err);
}

}  // namespace audio_alsa
