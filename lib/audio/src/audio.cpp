// Sound files with libsndfile, resampling with libsoxr, downmixing.
#include "beckon/audio/audio.hpp"

#include <sndfile.h>
#include <soxr.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "beckon/files/files.hpp"

namespace beckon::audio {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw AudioError("audio file '" + name + "': " + what);
}

std::int16_t clamp16(double x) { return static_cast<std::int16_t>(std::clamp(std::lround(x), -32768L, 32767L)); }

struct SndfileClose {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
using Sndfile = std::unique_ptr<SNDFILE, SndfileClose>;

// libsndfile reads through these from a byte span.
struct MemoryFile {
  std::span<const std::byte> bytes;
  sf_count_t pos = 0;

  static sf_count_t length(void* self) { return static_cast<sf_count_t>(static_cast<MemoryFile*>(self)->bytes.size()); }
  static sf_count_t seek(sf_count_t offset, int whence, void* self) {
    auto* m = static_cast<MemoryFile*>(self);
    const sf_count_t base = whence == SEEK_SET ? 0 : whence == SEEK_CUR ? m->pos : length(self);
    m->pos = std::clamp<sf_count_t>(base + offset, 0, length(self));
    return m->pos;
  }
  static sf_count_t read(void* out, sf_count_t count, void* self) {
    auto* m = static_cast<MemoryFile*>(self);
    const sf_count_t n = std::clamp<sf_count_t>(count, 0, length(self) - m->pos);
    if (n == 0) return 0;  // an empty file's span has no data() to copy from
    std::memcpy(out, m->bytes.data() + m->pos, static_cast<std::size_t>(n));
    m->pos += n;
    return n;
  }
  static sf_count_t write(const void*, sf_count_t, void*) { return 0; }
  static sf_count_t tell(void* self) { return static_cast<MemoryFile*>(self)->pos; }
};

// libsndfile plays a WAV file cut off while it was written as far as it goes, noting its data
// chunk as "data : DECLARED (should be FOUND)" in its log, a short read when the cut came inside
// the header, or no data chunk at all when it came before it; beckon refuses them (a recording must be whole). A declared size of 0xFFFFFFFF
// is a streaming writer's "unknown", not a cut. Empty when the file is whole.
std::string truncated_data(SNDFILE* f, const SF_INFO& info) {
  const int container = info.format & SF_FORMAT_TYPEMASK;
  if (container != SF_FORMAT_WAV && container != SF_FORMAT_WAVEX && container != SF_FORMAT_RF64) return {};
  char log[8192] = {};
  sf_command(f, SFC_GET_LOG_INFO, log, sizeof log);
  std::istringstream lines(log);
  bool data_chunk = false;
  for (std::string line; std::getline(lines, line);) {
    unsigned long long declared = 0, found = 0;
    const int fields = std::sscanf(line.c_str(), "data : %llu (should be %llu)", &declared, &found);
    data_chunk = data_chunk || fields >= 1;
    if (line.find("returned short count") != std::string::npos) return "the file ends inside its header";
    if (fields == 2 && declared != 0xFFFFFFFFull && declared > found)
      return "the header announces " + std::to_string(declared) + " bytes, the file has " + std::to_string(found);
  }
  return data_chunk ? std::string() : "the file ends before its data chunk";
}

// Whole frames as interleaved int16, with beckon's checks on what libsndfile opened.
Pcm16 read_open(SNDFILE* f, const SF_INFO& info, const std::string& name) {
  if (info.channels <= 0) fail(name, "header says zero channels");
  if (info.samplerate < static_cast<int>(kMinSampleRate) || info.samplerate > static_cast<int>(kMaxSampleRate))
    fail(name, "implausible sample rate " + std::to_string(info.samplerate) + " Hz (accepted: " +
                   std::to_string(kMinSampleRate) + ".." + std::to_string(kMaxSampleRate) + ")");
  if (const std::string cut = truncated_data(f, info); !cut.empty()) fail(name, "truncated data: " + cut);
  Pcm16 out;
  out.sample_rate = static_cast<std::uint32_t>(info.samplerate);
  out.channels = static_cast<std::uint16_t>(info.channels);
  const std::size_t n = static_cast<std::size_t>(info.frames) * out.channels;
  sf_count_t got = 0;
  const int encoding = info.format & SF_FORMAT_SUBMASK;
  if (encoding == SF_FORMAT_FLOAT || encoding == SF_FORMAT_DOUBLE) {
    // Floats are -1..1: scaled to int16 here (libsndfile would truncate them), clipped beyond.
    std::vector<double> values(n);
    got = sf_readf_double(f, values.data(), info.frames);
    out.samples.resize(static_cast<std::size_t>(std::max<sf_count_t>(got, 0)) * out.channels);
    for (std::size_t i = 0; i < out.samples.size(); ++i)
      out.samples[i] = std::isfinite(values[i]) ? clamp16(std::clamp(values[i], -1.0, 1.0) * 32767.0) : 0;
  } else {
    // Integer encodings keep their top 16 bits; compressed ones decode to int16 directly.
    out.samples.resize(n);
    got = sf_readf_short(f, out.samples.data(), info.frames);
    out.samples.resize(static_cast<std::size_t>(std::max<sf_count_t>(got, 0)) * out.channels);
  }
  if (got < 0 || sf_error(f) != SF_ERR_NO_ERROR) fail(name, std::string("cannot decode: ") + sf_strerror(f));
  return out;
}

std::string open_error(const std::string& reason) {
  // libsndfile's "Format not recognised." for text, empty files and the like.
  if (reason.find("not recognised") != std::string::npos)
    return "not a RIFF/WAVE file, nor any other sound format libsndfile reads (" + reason + ")";
  return reason;
}

std::vector<std::byte> slurp(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) fail(file.string(), "is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file.string(), std::string("cannot open: ") + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) fail(file.string(), "cannot read its size");
  in.seekg(0);
  std::vector<std::byte> bytes(static_cast<std::size_t>(size));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), size)) fail(file.string(), "read error");
  return bytes;
}

}  // namespace

Pcm16 decode_sound(std::span<const std::byte> bytes, const std::string& name) {
  MemoryFile memory{bytes};
  SF_VIRTUAL_IO io{&MemoryFile::length, &MemoryFile::seek, &MemoryFile::read, &MemoryFile::write, &MemoryFile::tell};
  SF_INFO info{};
  const Sndfile f(sf_open_virtual(&io, SFM_READ, &info, &memory));
  if (!f) fail(name, open_error(sf_strerror(nullptr)));
  return read_open(f.get(), info, name);
}

Pcm16 read_sound(const std::filesystem::path& file) { return decode_sound(slurp(file), file.string()); }

Pcm16 parse_raw(std::span<const std::byte> bytes, RawFormat format, const std::string& name) {
  if (format.channels == 0) fail(name, "raw format declares zero channels");
  if (format.sample_rate < kMinSampleRate || format.sample_rate > kMaxSampleRate)
    fail(name, "raw format declares an implausible sample rate of " + std::to_string(format.sample_rate) + " Hz");
  const std::size_t frame_bytes = 2u * format.channels;
  if (bytes.size() % frame_bytes != 0)
    fail(name, "truncated data: " + std::to_string(bytes.size()) + " bytes is not a whole number of " +
                   std::to_string(frame_bytes) + "-byte s16le frames");
  if (bytes.empty()) return Pcm16{format.sample_rate, format.channels, {}};
  MemoryFile memory{bytes};
  SF_VIRTUAL_IO io{&MemoryFile::length, &MemoryFile::seek, &MemoryFile::read, &MemoryFile::write, &MemoryFile::tell};
  SF_INFO info{};
  info.samplerate = static_cast<int>(format.sample_rate);
  info.channels = format.channels;
  info.format = SF_FORMAT_RAW | SF_FORMAT_PCM_16 | SF_ENDIAN_LITTLE;
  const Sndfile f(sf_open_virtual(&io, SFM_READ, &info, &memory));
  if (!f) fail(name, sf_strerror(nullptr));
  return read_open(f.get(), info, name);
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
  return is_raw_extension(file) ? read_raw(file, raw_format) : read_sound(file);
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
  const std::size_t frames_out =
      static_cast<std::size_t>((static_cast<std::uint64_t>(in.frames()) * target_rate + in.sample_rate - 1) / in.sample_rate);
  Pcm16 out{target_rate, in.channels, std::vector<std::int16_t>(frames_out * in.channels)};
  soxr_io_spec_t io = soxr_io_spec(SOXR_INT16_I, SOXR_INT16_I);
  io.flags |= SOXR_NO_DITHER;  // rounded, not dithered: the same input always gives the same samples
  const soxr_quality_spec_t quality = soxr_quality_spec(SOXR_HQ, 0);
  std::size_t done = 0;
  const soxr_error_t error = soxr_oneshot(in.sample_rate, target_rate, in.channels, in.samples.data(), in.frames(), nullptr,
                                          out.samples.data(), frames_out, &done, &io, &quality, nullptr);
  if (error) throw AudioError(std::string("resample: libsoxr: ") + error);
  out.samples.resize(done * in.channels);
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

void write_wav(const std::filesystem::path& file, const Pcm16& pcm) {
  if (pcm.channels == 0 || pcm.sample_rate < kMinSampleRate || pcm.sample_rate > kMaxSampleRate)
    throw AudioError(file.string() + ": cannot write " + std::to_string(pcm.channels) + " channel(s) at " +
                     std::to_string(pcm.sample_rate) + " Hz");
  // Written next to the file and renamed over it, so a reader never sees half of it.
  files::PartialFile partial(file);
  {
    SF_INFO info{};
    info.samplerate = static_cast<int>(pcm.sample_rate);
    info.channels = pcm.channels;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
    const Sndfile f(sf_open(partial.path().c_str(), SFM_WRITE, &info));
    if (!f) throw AudioError(file.string() + ": cannot write (" + sf_strerror(nullptr) + ")");
    const auto frames = static_cast<sf_count_t>(pcm.frames());
    if (sf_writef_short(f.get(), pcm.samples.data(), frames) != frames)
      throw AudioError(file.string() + ": cannot write (" + sf_strerror(f.get()) + ")");
  }
  try {
    partial.commit();
  } catch (const files::FileError& e) {
    throw AudioError(e.what());
  }
}

}  // namespace beckon::audio
