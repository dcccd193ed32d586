// audio.file: plays WAV or raw files as a stream of AudioChunk messages, paced like a microphone,
// one utterance per file, for recognisers to be run and evaluated without a sound card.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "beckon/audio/audio.hpp"
#include "beckon/plugin.hpp"

namespace {

namespace fs = std::filesystem;
namespace audio = beckon::audio;

// One file to play and the name its chunks carry.
struct Track {
  fs::path file;
  std::string utterance_id;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool is_labels_file(const fs::path& p) { return lower(p.extension().string()) == ".tsv"; }

// `relative/path<TAB>words` per line; paths relative to the labels file's folder. The ids are
// the paths as written, so an evaluator can join results with the same labels file.
std::vector<Track> read_labels(const fs::path& labels) {
  std::ifstream in(labels);
  if (!in) throw std::runtime_error("cannot read labels file '" + labels.string() + "': " + std::strerror(errno));
  std::vector<Track> tracks;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.front() == '#') continue;
    const std::string relative = line.substr(0, line.find('\t'));
    if (relative.empty()) continue;
    tracks.push_back({labels.parent_path() / relative, relative});
  }
  return tracks;
}

// Every .wav directly in the folder, by name, so the order is the same on every machine.
std::vector<Track> read_directory(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && lower(e.path().extension().string()) == ".wav") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<Track> tracks;
  for (const fs::path& f : files) tracks.push_back({f, f.string()});
  return tracks;
}

}  // namespace

class AudioFile : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "audio.file",
        .kind = beckon::Kind::sensor,
        .version = "1.0.0",
        .description =
            "Plays WAV or raw PCM files as a stream of audio chunks paced like a microphone: one "
            "file, a folder of .wav, or a labels file (.tsv); each file ends with end_of_stream.",
        .license = "Apache-2.0",
        .params =
            {Param::path("input", "",
                         "a .wav/.raw/.pcm file, a folder of .wav files (sorted by name), or a "
                         "labels file (.tsv: relative/path<TAB>words); empty = use 'files'"),
             Param::list("files", beckon::Json::array(),
                         "files to play in order, when 'input' is empty (relative to the working "
                         "directory)"),
             Param::integer("rate", 16000, "sample rate of the chunks; 0 = each file's own rate")
                 .range(0, audio::kMaxSampleRate)
                 .unit("Hz"),
             Param::boolean("mono", false,
                            "downmix to one channel (false: channels carried unchanged)"),
             Param::real("chunk_ms", 20.0, "duration of one chunk").range(1, 1000).unit("ms"),
             Param::boolean(
                 "realtime", true,
                 "pace chunks at their duration on the host clock (false: back to back)"),
             Param::real("gap", 0.5, "pause between two files").range(0, 60).unit("s"),
             Param::integer("raw_rate", 16000, "sample rate of .raw/.pcm files (s16le)")
                 .range(audio::kMinSampleRate, audio::kMaxSampleRate)
                 .unit("Hz"),
             Param::integer("raw_channels", 1, "channel count of .raw/.pcm files").range(1, 64),
             Param::boolean("loop", false,
                            "start again after the last file (input never finishes)")},
        .topics = {beckon::writes<beckon_msg_AudioChunk>(
            "audio", "beckon/audio", beckon::Qos::sensor,
            "interleaved PCM16 chunks; end_of_stream on each file's last")}};
  }

  void on_configure() override {
    audio_ = publisher<beckon_msg_AudioChunk>("audio");
    rate_ = param<std::uint32_t>("rate");
    if (rate_ != 0 && rate_ < audio::kMinSampleRate)
      throw std::runtime_error("rate " + std::to_string(rate_) + " Hz is below " +
                               std::to_string(audio::kMinSampleRate) + " (0 keeps each file's rate)");
    mono_ = param<bool>("mono");
    chunk_s_ = param<double>("chunk_ms") / 1000.0;
    realtime_ = param<bool>("realtime");
    gap_s_ = param<double>("gap");
    raw_format_ = {param<std::uint32_t>("raw_rate"), param<std::uint16_t>("raw_channels")};
    loop_ = param<bool>("loop");
    tracks_ = playlist();
    check_tracks();
    next_track_ = 0;
    sequence_ = 0;
    current_.reset();
    played_any_ = false;
    // Host timers only, so the replay clock plays the files identically on every run.
    next_ = after(beckon::nanoseconds(0), [this] { play(); });
  }

  void on_cleanup() override {
    current_.reset();
    tracks_.clear();
  }

 private:
  struct Playing {
    Track track;
    audio::Pcm16 sound;
    std::size_t next_frame = 0;
    std::int64_t start_ns = 0;  // host time its first chunk was sent
  };

  std::vector<Track> playlist() const {
    const std::string input = param<std::string>("input");
    const std::vector<std::string> files = param<std::vector<std::string>>("files");
    if (!input.empty() && !files.empty()) throw std::runtime_error("give either 'input' or 'files', not both");
    std::vector<Track> tracks;
    if (!input.empty()) {
      std::error_code ec;
      const fs::path path(input);
      if (fs::is_directory(path, ec)) tracks = read_directory(path);
      else if (is_labels_file(path)) tracks = read_labels(path);
      else tracks.push_back({path, input});
      if (tracks.empty()) throw std::runtime_error("'" + input + "' lists no audio files");
    }
    for (const std::string& f : files) tracks.push_back({fs::path(f), f});
    return tracks;
  }

  // Reads every file once so a bad one is reported now, by name; playing re-reads them, so
  // memory holds one file at a time however long the list is.
  void check_tracks() {
    if (tracks_.empty()) {
      log_warn("no input and no files: nothing to play");
      return;
    }
    std::vector<Track> good;
    std::string failures;
    for (const Track& t : tracks_) {
      try {
        audio::read_audio_file(t.file, raw_format_);
        good.push_back(t);
      } catch (const std::exception& e) {
        log_error(e.what(), " (skipped)");
        failures += std::string(failures.empty() ? "" : "; ") + e.what();
      }
    }
    if (good.empty()) throw std::runtime_error("no playable audio file: " + failures);
    tracks_ = std::move(good);
  }

  // Loads the next playable track into current_; false when the list is done.
  bool open_next() {
    while (true) {
      if (next_track_ >= tracks_.size()) {
        if (!loop_ || !played_any_) return false;  // looping over nothing playable would spin
        next_track_ = 0;
        played_any_ = false;
      }
      const Track& track = tracks_[next_track_++];
      try {
        audio::Pcm16 sound = audio::read_audio_file(track.file, raw_format_);
        if (mono_) sound = audio::downmix_to_mono(sound);
        if (rate_ != 0 && sound.sample_rate != rate_) sound = audio::resample(sound, rate_);
        current_ = Playing{track, std::move(sound), 0, 0};
        played_any_ = true;
        return true;
      } catch (const std::exception& e) {  // changed or removed since configure
        log_error(e.what(), " (skipped)");
      }
    }
  }

  void play() {
    if (!current_ && !open_next()) {
      if (!tracks_.empty()) log_info("played ", tracks_.size(), " file(s)");
      input_finished();
      return;
    }
    Playing& p = *current_;
    if (p.next_frame == 0) p.start_ns = now_ns();
    const std::size_t frames_total = p.sound.frames();
    const auto chunk_frames = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(chunk_s_ * p.sound.sample_rate)));
    const std::size_t frames = std::min(chunk_frames, frames_total - p.next_frame);
    const bool last = p.next_frame + frames >= frames_total;
    publish(p, frames, last);
    p.next_frame += frames;
    // The next chunk is due when this one has been heard. Its due time is counted from the
    // file's first chunk, so the executor's wake-up latency does not add up over a long file;
    // the wait never exceeds one chunk, whatever the wall clock does.
    std::int64_t delay_ns = 0;
    if (realtime_) {
      const std::int64_t nominal = frames_to_ns(frames, p.sound.sample_rate);
      const std::int64_t due = p.start_ns + frames_to_ns(p.next_frame, p.sound.sample_rate);
      delay_ns = std::clamp<std::int64_t>(due - now_ns(), 0, nominal);
    }
    if (last) {
      log_debug("played ", p.track.utterance_id);
      current_.reset();
      delay_ns += beckon::to_nanoseconds(gap_s_).count();
    }
    next_ = after(beckon::nanoseconds(delay_ns), [this] { play(); });
  }

  // Exact for any length (no overflow of frames * 1e9).
  static std::int64_t frames_to_ns(std::size_t frames, std::uint32_t rate) {
    constexpr std::int64_t kNsPerS = 1'000'000'000;
    return static_cast<std::int64_t>(frames / rate) * kNsPerS +
           static_cast<std::int64_t>(frames % rate) * kNsPerS / static_cast<std::int64_t>(rate);
  }

  void publish(const Playing& p, std::size_t frames, bool last) {
    beckon::Sample<beckon_msg_AudioChunk> chunk;
    beckon::set_stamp(chunk->header, now_ns(), "");
    chunk->sample_rate = p.sound.sample_rate;
    chunk->channels = p.sound.channels;
    const std::size_t count = frames * p.sound.channels;
    if (count > 0) {
      auto& seq = chunk->samples;
      seq._buffer = static_cast<std::int16_t*>(dds_alloc(sizeof(std::int16_t) * count));
      seq._maximum = seq._length = static_cast<std::uint32_t>(count);
      seq._release = true;
      std::copy_n(p.sound.samples.begin() + static_cast<std::ptrdiff_t>(p.next_frame * p.sound.channels), count,
                  seq._buffer);
    }
    chunk->sequence = sequence_++;
    beckon::assign(chunk->source, name());
    chunk->end_of_stream = last;
    beckon::assign(chunk->utterance_id, p.track.utterance_id);
    if (!audio_.publish(*chunk)) log_warn("could not publish an audio chunk");
  }

  beckon::Publisher<beckon_msg_AudioChunk> audio_;
  std::uint32_t rate_ = 16000;
  bool mono_ = false;
  double chunk_s_ = 0.02;
  bool realtime_ = true;
  double gap_s_ = 0.5;
  audio::RawFormat raw_format_;
  bool loop_ = false;
  std::vector<Track> tracks_;  // playable files, in order
  std::size_t next_track_ = 0;
  std::optional<Playing> current_;
  std::uint64_t sequence_ = 0;  // chunks published since configure
  bool played_any_ = false;     // in this pass over the list
  beckon::Timer next_;  // the next chunk, when it is due
};

BECKON_PLUGIN(AudioFile)
