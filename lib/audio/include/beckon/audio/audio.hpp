// Audio for plugins: read WAV and headerless raw files into 16-bit PCM, resample with a
// band-limited (Kaiser-windowed sinc) filter, downmix to mono. Library beckon::audio.
//
//   beckon::audio::Pcm16 sound = beckon::audio::read_audio_file("hello.wav");
//   sound = beckon::audio::resample(sound, 16000);
//   sound = beckon::audio::downmix_to_mono(sound);
//
// Every failure is an AudioError whose message names the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace beckon::audio {

class AudioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Interleaved 16-bit samples: frame 0 (channel 0, 1, ...), then frame 1, ...
struct Pcm16 {
  std::uint32_t sample_rate = 0;  // frames per second
  std::uint16_t channels = 0;
  std::vector<std::int16_t> samples;

  std::size_t frames() const { return channels == 0 ? 0 : samples.size() / channels; }
  double duration_s() const { return sample_rate == 0 ? 0.0 : static_cast<double>(frames()) / sample_rate; }
};

// The format of a headerless file: signed 16-bit little-endian, interleaved.
struct RawFormat {
  std::uint32_t sample_rate = 16000;
  std::uint16_t channels = 1;
};

// Sample rates outside this range are taken for a corrupt header.
inline constexpr std::uint32_t kMinSampleRate = 1000;
inline constexpr std::uint32_t kMaxSampleRate = 768000;

// RIFF/WAVE: PCM integer 8 (unsigned), 16, 24 and 32 bit, IEEE float 32 and 64 bit, plain or
// WAVE_FORMAT_EXTENSIBLE, any channel count. Unknown chunks are skipped. `name` is what error
// messages call the data (usually its file path).
Pcm16 parse_wav(std::span<const std::byte> bytes, const std::string& name);
Pcm16 read_wav(const std::filesystem::path& file);

// A PCM16 RIFF/WAVE file (any channel count), written under a temporary name and renamed, so a
// reader watching the folder never sees half a file. Throws AudioError naming the file.
void write_wav(const std::filesystem::path& file, const Pcm16& pcm);

// Headerless s16le with a declared format.
Pcm16 parse_raw(std::span<const std::byte> bytes, RawFormat format, const std::string& name);
Pcm16 read_raw(const std::filesystem::path& file, RawFormat format);

// By extension: .raw and .pcm are headerless (raw_format), everything else is read as WAV.
Pcm16 read_audio_file(const std::filesystem::path& file, RawFormat raw_format = {});
bool is_raw_extension(const std::filesystem::path& file);

// Band-limited resampling to target_rate (each channel separately). Content above the lower of
// the two Nyquist frequencies is removed; the passband reaches ~90% of it. Same rate: a copy.
Pcm16 resample(const Pcm16& in, std::uint32_t target_rate);

// The mean of all channels, one channel out. Mono in: a copy.
Pcm16 downmix_to_mono(const Pcm16& in);

}  // namespace beckon::audio
