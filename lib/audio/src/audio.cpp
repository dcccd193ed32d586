// WAV/raw reading, conversion to PCM16, windowed-sinc resampling and downmixing.
#include "beckon/audio/audio.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <numeric>
#include <optional>
#include <string_view>

namespace beckon::audio {
namespace {

constexpr std::uint16_t kFormatPcm = 0x0001;
constexpr std::uint16_t kFormatFloat = 0x0003;
constexpr std::uint16_t kFormatExtensible = 0xFFFE;
// A streaming writer that never went back to fill in the data size leaves this.
constexpr std::uint32_t kUnknownDataSize = 0xFFFFFFFF;

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw AudioError("audio file '" + name + "': " + what);
}

std::uint16_t u16(std::span<const std::byte> b, std::size_t at) {
  return static_cast<std::uint16_t>(std::to_integer<unsigned>(b[at]) | std::to_integer<unsigned>(b[at + 1]) << 8);
}
std::uint32_t u32(std::span<const std::byte> b, std::size_t at) {
  return static_cast<std::uint32_t>(u16(b, at)) | static_cast<std::uint32_t>(u16(b, at + 2)) << 16;
}
std::string_view tag(std::span<const std::byte> b, std::size_t at) {
  return {reinterpret_cast<const char*>(b.data() + at), 4};
}

// Names of the non-PCM formats people meet, for an error that says what the file is.
std::string format_name(std::uint16_t format_tag) {
  switch (format_tag) {
    case 0x0002: return "Microsoft ADPCM";
    case 0x0006: return "A-law";
    case 0x0007: return "mu-law";
    case 0x0011: return "IMA ADPCM";
    case 0x0031: return "GSM 6.10";
    case 0x0050: return "MPEG";
    case 0x0055: return "MP3";
    default: {
      char hex[16];
      std::snprintf(hex, sizeof hex, "0x%04x", format_tag);
      return std::string("format tag ") + hex;
    }
  }
}

struct WavFormat {
  std::uint16_t format_tag = 0;  // PCM or float after resolving WAVE_FORMAT_EXTENSIBLE
  std::uint16_t channels = 0;
  std::uint32_t sample_rate = 0;
  std::uint16_t block_align = 0;
  std::uint16_t bits = 0;  // container size per sample
};

WavFormat parse_fmt(std::span<const std::byte> chunk, const std::string& name) {
  if (chunk.size() < 16) fail(name, "truncated header: fmt chunk has " + std::to_string(chunk.size()) + " bytes, needs 16");
  WavFormat f;
  f.format_tag = u16(chunk, 0);
  f.channels = u16(chunk, 2);
  f.sample_rate = u32(chunk, 4);
  f.block_align = u16(chunk, 12);
  f.bits = u16(chunk, 14);
  if (f.format_tag == kFormatExtensible) {
    // cbSize(2) validBits(2) channelMask(4) subFormat GUID(16): its first two bytes are the tag.
    if (chunk.size() < 40) fail(name, "truncated header: extensible fmt chunk has " + std::to_string(chunk.size()) + " bytes, needs 40");
    f.format_tag = u16(chunk, 24);
  }
  const bool pcm = f.format_tag == kFormatPcm && (f.bits == 8 || f.bits == 16 || f.bits == 24 || f.bits == 32);
  const bool real = f.format_tag == kFormatFloat && (f.bits == 32 || f.bits == 64);
  if (f.format_tag != kFormatPcm && f.format_tag != kFormatFloat)
    fail(name, "unsupported encoding " + format_name(f.format_tag) +
                   " (supported: PCM 8/16/24/32-bit integer, 32/64-bit float)");
  if (!pcm && !real)
    fail(name, "unsupported encoding: " + std::string(f.format_tag == kFormatPcm ? "PCM" : "float") + " with " +
                   std::to_string(f.bits) + " bits per sample");
  if (f.channels == 0) fail(name, "header says zero channels");
  if (f.sample_rate < kMinSampleRate || f.sample_rate > kMaxSampleRate)
    fail(name, "implausible sample rate " + std::to_string(f.sample_rate) + " Hz (accepted: " +
                   std::to_string(kMinSampleRate) + ".." + std::to_string(kMaxSampleRate) + ")");
  if (f.block_align != static_cast<std::uint32_t>(f.channels) * (f.bits / 8))
    fail(name, "inconsistent header: block align " + std::to_string(f.block_align) + " for " +
                   std::to_string(f.channels) + " channels of " + std::to_string(f.bits) + " bits");
  return f;
}

std::int16_t clamp16(double x) {
  return static_cast<std::int16_t>(std::clamp(std::lround(x), -32768L, 32767L));
}

// One sample of the container format as int16: integers keep their top 16 bits (so 24- and
// 32-bit audio is not clipped), floats in -1..1 are scaled.
std::int16_t decode_sample(const std::byte* p, const WavFormat& f) {
  const auto byte = [p](int i) { return std::to_integer<std::uint32_t>(p[i]); };
  if (f.format_tag == kFormatFloat) {
    double x = 0;
    if (f.bits == 32) {
      const std::uint32_t bits = byte(0) | byte(1) << 8 | byte(2) << 16 | byte(3) << 24;
      float v;
      std::memcpy(&v, &bits, sizeof v);
      x = v;
    } else {
      std::uint64_t bits = 0;
      for (int i = 7; i >= 0; --i) bits = bits << 8 | byte(i);
      std::memcpy(&x, &bits, sizeof x);
    }
    if (!std::isfinite(x)) return 0;
    return clamp16(std::clamp(x, -1.0, 1.0) * 32767.0);
  }
  switch (f.bits) {
    case 8: return static_cast<std::int16_t>((static_cast<int>(byte(0)) - 128) * 256);  // 8-bit WAV is unsigned
    case 16: return static_cast<std::int16_t>(byte(0) | byte(1) << 8);
    case 24: return static_cast<std::int16_t>(byte(1) | byte(2) << 8);
    default: return static_cast<std::int16_t>(byte(2) | byte(3) << 8);
  }
}

std::vector<std::byte> slurp(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) fail(file.string(), "is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file.string(), std::string("cannot open: ") + std::strerror(errno));
  std::vector<std::byte> bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) fail(file.string(), "cannot read its size");
  in.seekg(0);
  bytes.resize(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) fail(file.string(), "read error");
  return bytes;
}

// --- resampling ----------------------------------------------------------------------------

constexpr int kZeroCrossings = 32;      // per side: the filter's length in lobes of its sinc
constexpr double kRolloff = 0.92;       // passband edge as a fraction of the lower Nyquist
constexpr double kKaiserBeta = 9.0;     // ~90 dB stopband
constexpr std::uint64_t kMaxPhases = 4096;  // exact polyphase tables up to this many phases

double bessel_i0(double x) {
  double sum = 1, term = 1;
  for (int k = 1; k < 50; ++k) {
    term *= (x / (2 * k)) * (x / (2 * k));
    sum += term;
    if (term < sum * 1e-16) break;
  }
  return sum;
}

// A low-pass filter with cutoff `cutoff` (cycles per input sample, < 0.5) evaluated `d` input
// samples from its centre; zero beyond half_width.
struct Kernel {
  double cutoff;
  double half_width;
  double i0_beta = bessel_i0(kKaiserBeta);

  double operator()(double d) const {
    if (std::fabs(d) >= half_width) return 0.0;
    const double x = 2 * cutoff * d;
    const double sinc = x == 0 ? 1.0 : std::sin(std::numbers::pi * x) / (std::numbers::pi * x);
    const double r = d / half_width;
    const double window = bessel_i0(kKaiserBeta * std::sqrt(std::max(0.0, 1 - r * r))) / i0_beta;
    return 2 * cutoff * sinc * window;
  }
};

}  // namespace

Pcm16 parse_wav(std::span<const std::byte> bytes, const std::string& name) {
  if (bytes.size() < 12 || tag(bytes, 0) != "RIFF" || tag(bytes, 8) != "WAVE") {
    if (bytes.size() >= 4 && (tag(bytes, 0) == "RF64" || tag(bytes, 0) == "RIFX"))
      fail(name, "unsupported container " + std::string(tag(bytes, 0)) + " (only little-endian RIFF/WAVE)");
    fail(name, "not a RIFF/WAVE file");
  }
  std::optional<WavFormat> format;
  std::optional<std::span<const std::byte>> data;
  std::size_t at = 12;
  while (at + 8 <= bytes.size() && !(format && data)) {
    const std::string_view id = tag(bytes, at);
    const std::uint32_t size = u32(bytes, at + 4);
    const std::size_t body = at + 8;
    const std::size_t available = bytes.size() - body;
    if (id == "data") {
      if (size == kUnknownDataSize) {
        data = bytes.subspan(body);
      } else if (size > available) {
        fail(name, "truncated data: the header announces " + std::to_string(size) + " bytes, the file has " +
                       std::to_string(available));
      } else {
        data = bytes.subspan(body, size);
      }
    } else if (size > available) {
      fail(name, "truncated header: chunk '" + std::string(id) + "' announces " + std::to_string(size) +
                     " bytes, the file has " + std::to_string(available));
    } else if (id == "fmt ") {
      format = parse_fmt(bytes.subspan(body, size), name);
    }  // other chunks (LIST, fact, cue, ...) carry nothing we need
    if (id == "data" && size == kUnknownDataSize) break;
    at = body + size + (size & 1);  // chunks are padded to an even size
  }
  if (!format) fail(name, data ? "truncated header: no fmt chunk before the end of the file" : "truncated header: no fmt chunk");
  if (!data) fail(name, "truncated data: no data chunk");
  const WavFormat& f = *format;
  if (data->size() % f.block_align != 0)
    fail(name, "truncated data: " + std::to_string(data->size()) + " bytes is not a whole number of " +
                   std::to_string(f.block_align) + "-byte frames");
  Pcm16 out;
  out.sample_rate = f.sample_rate;
  out.channels = f.channels;
  const std::size_t width = f.bits / 8;
  const std::size_t count = data->size() / width;
  out.samples.resize(count);
  for (std::size_t i = 0; i < count; ++i) out.samples[i] = decode_sample(data->data() + i * width, f);
  return out;
}

Pcm16 read_wav(const std::filesystem::path& file) { return parse_wav(slurp(file), file.string()); }

Pcm16 parse_raw(std::span<const std::byte> bytes, RawFormat format, const std::string& name) {
  if (format.channels == 0) fail(name, "raw format declares zero channels");
  if (format.sample_rate < kMinSampleRate || format.sample_rate > kMaxSampleRate)
    fail(name, "raw format declares an implausible sample rate of " + std::to_string(format.sample_rate) + " Hz");
  const std::size_t frame_bytes = 2u * format.channels;
  if (bytes.size() % frame_bytes != 0)
    fail(name, "truncated data: " + std::to_string(bytes.size()) + " bytes is not a whole number of " +
                   std::to_string(frame_bytes) + "-byte s16le frames");
  Pcm16 out;
  out.sample_rate = format.sample_rate;
  out.channels = format.channels;
  out.samples.resize(bytes.size() / 2);
  for (std::size_t i = 0; i < out.samples.size(); ++i) out.samples[i] = static_cast<std::int16_t>(u16(bytes, 2 * i));
  return out;
}

Pcm16 read_raw(const std::filesystem::path& file, RawFormat format) {
  return parse_raw(slurp(file), format, file.string());
}

bool is_raw_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".raw" || ext == ".pcm";
}

Pcm16 read_audio_file(const std::filesystem::path& file, RawFormat raw_format) {
  return is_raw_extension(file) ? read_raw(file, raw_format) : read_wav(file);
}

Pcm16 resample(const Pcm16& in, std::uint32_t target_rate) {
  if (target_rate < kMinSampleRate || target_rate > kMaxSampleRate)
    throw AudioError("resample: target rate " + std::to_string(target_rate) + " Hz is out of range");
  if (in.sample_rate == target_rate || in.frames() == 0) {
    Pcm16 copy = in;
    copy.sample_rate = target_rate;
    return copy;
  }
  if (in.sample_rate == 0 || in.channels == 0) throw AudioError("resample: input has no sample rate or channels");
  // Output frame n sits at input position n * down / up (exact, in integers).
  const std::uint64_t g = std::gcd(in.sample_rate, target_rate);
  const std::uint64_t up = target_rate / g;
  const std::uint64_t down = in.sample_rate / g;
  const double cutoff = 0.5 * kRolloff * std::min(1.0, static_cast<double>(target_rate) / in.sample_rate);
  const Kernel kernel{cutoff, kZeroCrossings / (2 * cutoff)};
  const int half = static_cast<int>(std::ceil(kernel.half_width));
  const int taps = 2 * half;  // input samples i-half+1 .. i+half around position i + phase/up

  // Coefficients for one phase, normalised to unit DC gain so silence stays silent and a
  // constant stays constant whatever the window did.
  const auto phase_taps = [&](double frac, std::vector<double>& out) {
    out.resize(static_cast<std::size_t>(taps));
    double sum = 0;
    for (int j = 0; j < taps; ++j) sum += out[static_cast<std::size_t>(j)] = kernel(frac - (j - half + 1));
    if (sum != 0)
      for (double& c : out) c /= sum;
  };
  std::vector<std::vector<double>> table;
  if (up <= kMaxPhases) {
    table.resize(up);
    for (std::uint64_t p = 0; p < up; ++p) phase_taps(static_cast<double>(p) / static_cast<double>(up), table[p]);
  }

  const std::uint64_t frames_in = in.frames();
  const std::uint64_t frames_out = (frames_in * up + down - 1) / down;
  const std::size_t ch = in.channels;
  Pcm16 out;
  out.sample_rate = target_rate;
  out.channels = in.channels;
  out.samples.resize(frames_out * ch);
  std::vector<double> scratch;
  std::vector<double> acc(ch);
  for (std::uint64_t n = 0; n < frames_out; ++n) {
    const std::uint64_t pos = n * down;
    const auto base = static_cast<std::int64_t>(pos / up);
    const std::uint64_t phase = pos % up;
    const std::vector<double>* coeffs = nullptr;
    if (!table.empty()) {
      coeffs = &table[phase];
    } else {
      phase_taps(static_cast<double>(phase) / static_cast<double>(up), scratch);
      coeffs = &scratch;
    }
    std::fill(acc.begin(), acc.end(), 0.0);
    // Frames before the start and after the end count as silence.
    const std::int64_t first = base - half + 1;
    const int j0 = static_cast<int>(std::max<std::int64_t>(0, -first));
    const int j1 = static_cast<int>(std::min<std::int64_t>(taps, static_cast<std::int64_t>(frames_in) - first));
    for (int j = j0; j < j1; ++j) {
      const double c = (*coeffs)[static_cast<std::size_t>(j)];
      const std::int16_t* frame = &in.samples[static_cast<std::size_t>(first + j) * ch];
      for (std::size_t k = 0; k < ch; ++k) acc[k] += c * frame[k];
    }
    for (std::size_t k = 0; k < ch; ++k) out.samples[n * ch + k] = clamp16(acc[k]);
  }
  return out;
}

Pcm16 downmix_to_mono(const Pcm16& in) {
  if (in.channels <= 1) return in;
  Pcm16 out;
  out.sample_rate = in.sample_rate;
  out.channels = 1;
  const std::size_t frames = in.frames();
  out.samples.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    long sum = 0;
    for (std::size_t k = 0; k < in.channels; ++k) sum += in.samples[f * in.channels + k];
    out.samples[f] = clamp16(static_cast<double>(sum) / in.channels);
  }
  return out;
}

namespace {

void put_le(std::ostream& out, std::uint32_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out.put(static_cast<char>((value >> (8 * i)) & 0xff));
}

}  // namespace

void write_wav(const std::filesystem::path& file, const Pcm16& pcm) {
  if (pcm.channels == 0 || pcm.sample_rate < kMinSampleRate || pcm.sample_rate > kMaxSampleRate)
    throw AudioError(file.string() + ": cannot write " + std::to_string(pcm.channels) + " channel(s) at " +
                     std::to_string(pcm.sample_rate) + " Hz");
  const std::filesystem::path partial = std::filesystem::path(file).concat(".part");
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw AudioError(partial.string() + ": cannot write");
    const auto data_bytes = static_cast<std::uint32_t>(pcm.samples.size() * sizeof(std::int16_t));
    const std::uint32_t frame_bytes = 2u * pcm.channels;
    out.write("RIFF", 4);
    put_le(out, 36 + data_bytes, 4);
    out.write("WAVEfmt ", 8);
    put_le(out, 16, 4);  // fmt chunk size
    put_le(out, 1, 2);   // PCM
    put_le(out, pcm.channels, 2);
    put_le(out, pcm.sample_rate, 4);
    put_le(out, pcm.sample_rate * frame_bytes, 4);  // bytes per second
    put_le(out, frame_bytes, 2);
    put_le(out, 16, 2);  // bits per sample
    out.write("data", 4);
    put_le(out, data_bytes, 4);
    for (const std::int16_t v : pcm.samples) put_le(out, static_cast<std::uint16_t>(v), 2);
    if (!out.flush()) throw AudioError(partial.string() + ": cannot write");
  }
  std::error_code ec;
  std::filesystem::rename(partial, file, ec);
  if (ec) throw AudioError(file.string() + ": cannot write (" + ec.message() + ")");
}

}  // namespace beckon::audio
