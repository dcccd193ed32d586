// Audio for plugins: sound files into 16-bit PCM with libsndfile (WAV in every encoding it decodes,
// FLAC, Ogg Vorbis, AIFF, ...; headerless s16le too), resampling with libsoxr, downmixing, and
// WAV writing. Library beckon::audio.
//
//   beckon::audio::Pcm16 sound = beckon::audio::read_audio_file("hello.flac");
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

// A sound file in any format libsndfile reads, told by its content. Integer samples keep their
// top 16 bits, floats in -1..1 are scaled (and clipped). A file whose data chunk is shorter than
// its header declares (cut off while it was written) is refused, not played short. `name` is
// what error messages call the data (usually its file path).
Pcm16 decode_sound(std::span<const std::byte> bytes, const std::string& name);
Pcm16 read_sound(const std::filesystem::path& file);

// A PCM16 RIFF/WAVE file (any channel count), written under a temporary name and renamed, so a
// reader watching the folder never sees half a file. Throws AudioError naming the file.
void write_wav(const std::filesystem::path& file, const Pcm16& pcm);

// Headerless s16le with a declared format.
Pcm16 parse_raw(std::span<const std::byte> bytes, RawFormat format, const std::string& name);
Pcm16 read_raw(const std::filesystem::path& file, RawFormat format);

// By extension: .raw and .pcm are headerless (raw_format), everything else by its content.
Pcm16 read_audio_file(const std::filesystem::path& file, RawFormat raw_format = {});
bool is_raw_extension(const std::filesystem::path& file);

// Resampling to target_rate with libsoxr's high-quality preset (each channel separately):
// content above the lower of the two Nyquist frequencies is removed. Same rate: a copy.
Pcm16 resample(const Pcm16& in, std::uint32_t target_rate);

// The mean of all channels, one channel out. Mono in: a copy.
Pcm16 downmix_to_mono(const Pcm16& in);

}  // namespace beckon::audio
