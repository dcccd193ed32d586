// audio.direction: direction of arrival of a speaker from a microphone array's multichannel audio
// by SRP-PHAT (GCC-PHAT summed over every microphone pair), one SoundDirection per analysed window
// loud enough to be worth it. The DSP lives in doa.hpp so it is tested without DDS.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/plugin.hpp"
#include "doa.hpp"

namespace {

namespace doa = beckon::doa;

// The Microsoft Kinect v1's linear array, channel 0..3, metres along y (left positive).
const std::vector<double> kKinectPositions = {-0.113, 0.036, 0.076, 0.113};

constexpr std::uint32_t kMinRate = 1000;  // as beckon::audio: lower is a broken header or sender
constexpr std::uint32_t kMaxRate = 768000;
constexpr std::size_t kMaxLoggedProblems =
    64;  // distinct problems logged; the rest are dropped quietly

// mic_positions: numbers (a linear array along y) or [x, y] pairs (a planar array).
std::vector<doa::Point> parse_positions(const beckon::Json& list) {
  std::vector<doa::Point> mics;
  const auto bad = [](const std::string& why) {
    return std::runtime_error("mic_positions: " + why +
                              " (give numbers in metres along y, left positive, or [x, y] pairs)");
  };
  for (const beckon::Json& item : beckon::json::to_array(list)) {
    if (item.is_number()) {
      mics.push_back({0.0, beckon::json::to_double(item)});
    } else if (item.is_array() && beckon::json::to_array(item).size() == 2 && beckon::json::to_array(item)[0].is_number() &&
               beckon::json::to_array(item)[1].is_number()) {
      mics.push_back({beckon::json::to_double(beckon::json::to_array(item)[0]), beckon::json::to_double(beckon::json::to_array(item)[1])});
    } else {
      throw bad("item " + std::to_string(mics.size()) + " is neither a number nor an [x, y] pair");
    }
    if (!std::isfinite(mics.back().x) || !std::isfinite(mics.back().y))
      throw bad("item " + std::to_string(mics.size() - 1) + " is not finite");
  }
  if (mics.size() < 2) throw bad("need at least 2 microphones, got " + std::to_string(mics.size()));
  return mics;
}

std::string decimal(double v) {  // 4000 -> "4000", 0.5 -> "0.5"
  std::ostringstream s;
  s << v;
  return s.str();
}

using beckon::geometry::degrees;

}  // namespace

class AudioDirection : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    beckon::Json kinect = beckon::Json::array();
    for (const double y : kKinectPositions) kinect.push_back(beckon::Json(y));
    return {
        .name = "audio.direction",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description =
            "Direction of arrival of a speaker from a microphone array's multichannel audio by "
            "SRP-PHAT (GCC-PHAT over every microphone pair): one azimuth per analysed window above "
            "a level threshold. A linear array reports -90..+90 degrees (front and back are "
            "ambiguous).",
        .license = "Apache-2.0",
        .params =
            {Param::list(
                 "mic_positions", kinect,
                 "microphone positions in metres, one per channel in channel order: numbers "
                 "= along the y axis (left positive), or [x, y] pairs; default: Kinect v1"),
             Param::real("speed_of_sound", 343.0, "speed of sound").range(100, 2000).unit("m/s"),
             Param::real("window_ms", 64.0, "analysis window (zero-padded to a power of two)")
                 .range(4, 1000)
                 .unit("ms"),
             Param::real("hop_ms", 32.0, "time from one window to the next")
                 .range(1, 1000)
                 .unit("ms"),
             Param::real("min_level_db", -50.0, "windows quieter than this are not analysed")
                 .range(-120, 0)
                 .unit("dBFS"),
             Param::real("min_frequency", 300.0, "lowest frequency of the PHAT band")
                 .range(0, 384000)
                 .unit("Hz"),
             Param::real("max_frequency", 4000.0,
                         "highest frequency of the PHAT band (cut at Nyquist)")
                 .range(1, 384000)
                 .unit("Hz"),
             Param::real(
                 "phat_beta", 0.7,
                 "whitening exponent: cross spectra divided by |X_i X_j|^beta; 1 = pure PHAT, "
                 "lower keeps strong bins weightier (more robust to noise)")
                 .range(0, 1),
             Param::real("angle_resolution", 1.0,
                         "spacing of candidate azimuths before parabolic refinement")
                 .range(0.1, 10)
                 .unit("deg"),
             Param::string("frame_id", "mic_array",
                           "header.frame_id of the directions (the array frame)")},
        .topics = {
            beckon::reads<beckon_msg_AudioChunk>("audio", "beckon/audio", beckon::Qos::sensor,
                                                 "interleaved PCM16, one channel per microphone"),
            beckon::writes<beckon_msg_SoundDirection>(
                "direction", "beckon/sound_direction", beckon::Qos::sensor,
                "one direction per analysed window above min_level_db")}};
  }

  void on_configure() override {
    mics_ = parse_positions(param<beckon::Json>("mic_positions"));
    speed_of_sound_ = param<double>("speed_of_sound");
    window_s_ = param<double>("window_ms") / 1000.0;
    hop_s_ = param<double>("hop_ms") / 1000.0;
    min_level_db_ = param<double>("min_level_db");
    min_frequency_ = param<double>("min_frequency");
    max_frequency_ = param<double>("max_frequency");
    resolution_deg_ = param<double>("angle_resolution");
    phat_beta_ = param<double>("phat_beta");
    frame_id_ = param<std::string>("frame_id");
    if (!(max_frequency_ > min_frequency_))
      throw std::runtime_error("max_frequency (" + decimal(max_frequency_) +
                               " Hz) must be above min_frequency (" + decimal(min_frequency_) +
                               " Hz)");
    // Geometry and band checked now, so a bad config fails configure, at a rate whose Nyquist
    // frequency is above the band; the estimator for the stream's real rate is made when its
    // first chunk comes (a band above that rate's Nyquist frequency is reported then).
    try {
      const auto probe_rate =
          static_cast<std::uint32_t>(std::clamp(4 * max_frequency_, 16000.0, double{kMaxRate}));
      const doa::Estimator probe(settings(probe_rate));
      log_info(mics_.size(), " microphones, azimuths ", degrees(probe.min_azimuth()), "..",
               degrees(probe.max_azimuth()), " deg",
               probe.full_circle() ? "" : " (linear array: front and back are ambiguous)",
               ", window ", window_s_ * 1000, " ms, hop ", hop_s_ * 1000, " ms");
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("audio.direction: ") + e.what());
    }
    estimator_.reset();
    framer_.reset();
    stream_ = {};
    logged_.clear();
    direction_ = publisher<beckon_msg_SoundDirection>("direction");
    subscribe<beckon_msg_AudioChunk>("audio",
                                     [this](const beckon_msg_AudioChunk& c) { on_chunk(c); });
  }

  void on_cleanup() override {
    estimator_.reset();
    framer_.reset();
  }

 private:
  // What this instance knows of the stream it is following.
  struct Stream {
    bool open = false;    // a chunk came and the stream has not ended
    bool broken = false;  // its rate changed: ignored until it ends
    std::uint32_t rate = 0;
    std::string utterance_id;
    std::uint64_t next_sequence = 0;
    std::int64_t anchor_ns = 0;      // stamp of the latest chunk's first frame
    std::uint64_t anchor_frame = 0;  // and that frame's index in the framer
  };

  doa::Settings settings(std::uint32_t rate) const {
    doa::Settings s;
    s.mics = mics_;
    s.sample_rate = rate;
    s.window_frames =
        std::max<std::size_t>(4, static_cast<std::size_t>(std::lround(window_s_ * rate)));
    s.speed_of_sound = speed_of_sound_;
    s.min_frequency = min_frequency_;
    s.max_frequency = max_frequency_;
    s.resolution_deg = resolution_deg_;
    s.phat_beta = phat_beta_;
    return s;
  }

  // Logged once per distinct problem (key), since a stream of bad chunks would otherwise flood
  // the log; the text may say more than the key (which stream it was).
  void problem(const std::string& key, const std::string& text) {
    if (logged_.size() >= kMaxLoggedProblems || !logged_.insert(key).second) return;
    log_error("audio.direction: ", text, "; publishing no direction for it");
  }
  void problem(const std::string& text) { problem(text, text); }

  void on_chunk(const beckon_msg_AudioChunk& chunk) {
    const std::size_t samples = chunk.samples._length;
    const std::size_t channels = chunk.channels;
    const std::string from =
        "audio from '" + beckon::printable(beckon::str(chunk.source), 60) + "'";
    const bool ends = chunk.end_of_stream;
    if (samples == 0) {  // nothing to hear (an end-of-stream marker, a broken sender)
      if (ends) end_stream();
      return;
    }
    if (channels < 2) {
      problem(
          from + " has " + std::to_string(channels) + " channel" + (channels == 1 ? "" : "s") +
          "; a direction needs one channel per microphone (" + std::to_string(mics_.size()) +
          " in mic_positions), at least 2 (is the source downmixing, e.g. audio.file mono: true?)");
    } else if (channels != mics_.size()) {
      problem(from + " has " + std::to_string(channels) + " channels but mic_positions lists " +
              std::to_string(mics_.size()) + " microphones");
    } else if (chunk.sample_rate < kMinRate || chunk.sample_rate > kMaxRate) {
      problem(from + " has an implausible sample rate of " + std::to_string(chunk.sample_rate) +
              " Hz");
    } else if (samples % channels != 0) {
      problem(from + ": a chunk of " + std::to_string(samples) +
              " samples is not a whole number of " + std::to_string(channels) + "-channel frames");
    } else {
      accept(chunk, from);
    }
    if (ends) end_stream();
  }

  void accept(const beckon_msg_AudioChunk& chunk, const std::string& from) {
    const std::string_view utterance = beckon::str(chunk.utterance_id);
    // Another utterance is another stream even when its end_of_stream chunk was lost.
    if (stream_.open && utterance != stream_.utterance_id) end_stream();
    if (stream_.open && chunk.sample_rate != stream_.rate) {
      stream_.broken = true;
      problem(from + ": rate " + std::to_string(stream_.rate) + " -> " +
                  std::to_string(chunk.sample_rate),
              from + ": the sample rate changed mid-stream from " + std::to_string(stream_.rate) +
                  " to " + std::to_string(chunk.sample_rate) + " Hz (utterance '" +
                  beckon::printable(utterance, 80) + "'); ignoring the rest of that stream");
    }
    if (stream_.broken) return;
    if (!stream_.open) {
      if (!start_stream(chunk.sample_rate, from)) return;
      stream_.utterance_id = std::string(utterance);
    } else if (chunk.sequence != stream_.next_sequence) {
      framer_->reset();  // chunks were lost: no window across the gap
    }
    stream_.next_sequence = chunk.sequence + 1;
    stream_.anchor_ns = beckon::stamp_ns(chunk.header);
    stream_.anchor_frame = framer_->frames_received();
    framer_->push({chunk.samples._buffer, chunk.samples._length});
    while (std::optional<doa::Framer::Window> w = framer_->next()) analyse(*w);
  }

  // The first chunk of a stream fixes its rate; an estimator for another rate is rebuilt.
  bool start_stream(std::uint32_t rate, const std::string& from) {
    stream_ = {};
    stream_.open = true;
    stream_.rate = rate;
    if (!estimator_ || estimator_->settings().sample_rate != rate) {
      estimator_.reset();
      try {
        estimator_.emplace(settings(rate));
      } catch (const std::invalid_argument& e) {
        stream_.broken = true;
        problem(from + " at " + std::to_string(rate) + " Hz cannot be analysed: " + e.what());
        return false;
      }
    }
    const auto hop = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(hop_s_ * rate)));
    framer_.emplace(mics_.size(), estimator_->settings().window_frames, hop);
    return true;
  }

  void end_stream() {
    stream_ = {};
    if (framer_) framer_->reset();
  }

  void analyse(const doa::Framer::Window& window) {
    const double level = doa::level_dbfs(window.samples, mics_.size());
    if (!(level >= min_level_db_)) return;  // too quiet to say where it came from
    const doa::Estimate e = estimator_->estimate(window.samples);
    // Host time of the window's first frame, from the latest chunk's stamp.
    const auto offset = static_cast<std::int64_t>(window.first_frame) -
                        static_cast<std::int64_t>(stream_.anchor_frame);
    const std::int64_t stamp =
        stream_.anchor_ns + offset * 1'000'000'000 / static_cast<std::int64_t>(stream_.rate);
    beckon::Sample<beckon_msg_SoundDirection> d;
    beckon::set_stamp(d->header, stamp, frame_id_);
    d->azimuth = e.azimuth;
    d->confidence = e.confidence;
    d->level_db = level;
    beckon::assign(d->source, name());
    log_debug("azimuth ", degrees(e.azimuth), " deg, confidence ", e.confidence, ", level ", level,
              " dBFS");
    if (!direction_.publish(*d)) log_warn("could not publish a direction");
  }

  std::vector<doa::Point> mics_;
  double speed_of_sound_ = 343.0;
  double window_s_ = 0.064;
  double hop_s_ = 0.032;
  double min_level_db_ = -50.0;
  double min_frequency_ = 300.0;
  double max_frequency_ = 4000.0;
  double resolution_deg_ = 1.0;
  double phat_beta_ = 0.7;
  std::string frame_id_;
  std::optional<doa::Estimator> estimator_;  // for the current stream's rate
  std::optional<doa::Framer> framer_;
  Stream stream_;
  std::set<std::string> logged_;  // problems already logged
  beckon::Publisher<beckon_msg_SoundDirection> direction_;
};

BECKON_PLUGIN(AudioDirection)
