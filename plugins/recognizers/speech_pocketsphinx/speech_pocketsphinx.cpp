// speech.pocketsphinx: audio chunks -> utterances. pocketsphinx decodes each stretch of speech
// the endpointer cuts out, constrained by the deployment's JSGF grammar; a background decoder
// of frequent English words gives out-of-grammar speech somewhere better to go, and the margin
// between the two is the calibrated confidence. intent.grammar then turns utterances into
// intents, or asks again below its threshold, the same way for typed and spoken sentences.
#include <cmath>
#include <deque>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "beckon/grammar/grammar.hpp"
#include "beckon/plugin.hpp"
#include "beckon/speech/recognizer.hpp"
#include "beckon/speech/stream.hpp"

namespace {

namespace grammar = beckon::grammar;
namespace speech = beckon::speech;

constexpr int kModelRate = 16000;  // the en-us acoustic model's sample rate

struct DirectionSample {
  std::int64_t stamp_ns;
  double azimuth;
  double weight;
};

// Host time of a stream position: chunks carry the host time of their first frame.
struct TimeAnchor {
  std::uint64_t position;
  std::int64_t stamp_ns;
};

}  // namespace

class SpeechPocketsphinx : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "speech.pocketsphinx",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description =
            "Speech recognition with pocketsphinx constrained by a JSGF grammar (or keyword "
            "spotting): "
            "endpointing or push-to-talk, calibrated confidence, n-best, word timings, slots, "
            "speaker "
            "direction; ignores audio while the robot speaks.",
        .license = "Apache-2.0",
        .params =
            {Param::path("grammar", "", "JSGF grammar; empty = the shipped movement.gram"),
             Param::string("mode", "grammar",
                           "grammar: decode with the grammar; keywords: spot keyphrases")
                 .one_of({"grammar", "keywords"}),
             Param::list("keyphrases", beckon::Json::array(), "keyword mode: phrases to spot"),
             Param::real("keyword_threshold", 1e-20,
                         "keyword mode: pocketsphinx detection threshold")
                 .range(1e-60, 1),
             Param::path(
                 "model", "",
                 "folder with en-us/ and cmudict-en-us.dict; empty = Debian's pocketsphinx-en-us"),
             Param::integer("background_words", 100,
                            "frequent English words competing with the grammar; 0 = none")
                 .range(0, 20000),
             Param::integer(
                 "background_min_distance", speech::RecognizerOptions{}.background_min_distance,
                 "background words must differ from every grammar word by this many phones")
                 .range(1, 10),
             Param::real("calibration_slope", speech::Calibration{}.slope,
                         "confidence = 1/(1+exp(-(slope*margin+offset)))"),
             Param::real("calibration_offset", speech::Calibration{}.offset,
                         "see calibration_slope and README"),
             Param::string("endpointing", "auto",
                           "auto: find speech in the stream; push_to_talk: an utterance "
                           "is everything up to a chunk with end_of_stream")
                 .one_of({"auto", "push_to_talk"}),
             Param::real("short_pause_ms", 100, "pause that ends a sentence the grammar accepts")
                 .range(20, 2000)
                 .unit("ms"),
             Param::real("long_pause_ms", 500, "pause that ends any utterance")
                 .range(50, 5000)
                 .unit("ms"),
             Param::real("start_db", 12, "speech = this far above the noise floor")
                 .range(3, 40)
                 .unit("dB"),
             Param::real("min_level_db", -55, "quieter frames are never speech")
                 .range(-100, 0)
                 .unit("dBFS"),
             Param::integer("channel", 0, "channel of multichannel audio to decode").range(0, 63),
             Param::integer("nbest", 5, "hypotheses per utterance (1 = best only)").range(1, 20),
             Param::real(
                 "cold_redecode", speech::RecognizerOptions{}.cold_redecode_s,
                 "until this much audio was decoded, each utterance is decoded twice (the cepstral "
                 "mean starts far from a new microphone); 0 = never")
                 .range(0, 600)
                 .unit("s"),
             Param::list("pronunciations", beckon::Json::array(),
                         "extra dictionary entries, each \"word PH ON ES\" (CMU phones)"),
             Param::real("mute_tail_ms", 300,
                         "keep ignoring audio this long after the robot stopped speaking")
                 .range(0, 5000)
                 .unit("ms")},
        .topics = {beckon::reads<beckon_msg_AudioChunk>("audio", "beckon/audio",
                                                        beckon::Qos::sensor, "16 kHz PCM16 audio"),
                   beckon::reads<beckon_msg_SpeakingState>(
                       "speaking", "beckon/speaking", beckon::Qos::state,
                       "the robot's own voice: audio is ignored while it speaks"),
                   beckon::reads<beckon_msg_SoundDirection>(
                       "direction", "beckon/sound_direction", beckon::Qos::sensor,
                       "speaker direction (audio.direction), attached to utterances"),
                   beckon::writes<beckon_msg_Utterance>("utterance", "beckon/utterance",
                                                        beckon::Qos::command,
                                                        "one per recognised stretch of speech")}};
  }

  void on_configure() override {
    const std::string mode = param<std::string>("mode");
    speech::RecognizerOptions options;
    const std::string model = param<std::string>("model");
    const std::filesystem::path model_dir = model.empty() ? speech::default_model_dir() : std::filesystem::path(model);
    options.acoustic_model = model_dir / "en-us";
    options.dictionary = model_dir / "cmudict-en-us.dict";
    options.language_model = model_dir / "en-us.lm.bin";
    options.background_words = static_cast<int>(param<std::int64_t>("background_words"));
    options.background_min_distance = static_cast<int>(param<std::int64_t>("background_min_distance"));
    options.calibration = {param<double>("calibration_slope"), param<double>("calibration_offset")};
    options.nbest = static_cast<int>(param<std::int64_t>("nbest"));
    options.cold_redecode_s = param<double>("cold_redecode");
    for (const std::string& entry : param<std::vector<std::string>>("pronunciations")) {
      const auto space = entry.find(' ');
      if (space == std::string::npos || space == 0)
        throw std::runtime_error("pronunciations: '" + entry + "' is not \"word PH ON ES\"");
      options.pronunciations.emplace_back(entry.substr(0, space), entry.substr(space + 1));
    }
    if (mode == "keywords") {
      options.keyphrases = param<std::vector<std::string>>("keyphrases");
      if (options.keyphrases.empty()) throw std::runtime_error("mode keywords needs at least one keyphrase");
      options.keyword_threshold = param<double>("keyword_threshold");
    } else {
      try {
        grammar_.emplace(grammar::Grammar::load(grammar::grammar_file_or_shipped(param<std::string>("grammar"))));
      } catch (const grammar::GrammarError& e) {
        throw std::runtime_error("cannot load grammar: " + e.summary());
      }
      options.jsgf = grammar_->to_jsgf();
      options.grammar_words = grammar_->vocabulary();
    }
    try {
      recognizer_.emplace(options);
    } catch (const speech::SpeechError& e) {
      throw std::runtime_error(e.what());
    }
    speech::StreamOptions stream_options;
    stream_options.push_to_talk = param<std::string>("endpointing") == "push_to_talk";
    stream_options.endpointer.short_pause_ms = param<double>("short_pause_ms");
    stream_options.endpointer.long_pause_ms = std::max(param<double>("long_pause_ms"), stream_options.endpointer.short_pause_ms);
    stream_options.endpointer.start_db = param<double>("start_db");
    stream_options.endpointer.min_level_db = param<double>("min_level_db");
    std::function<bool(const std::string&)> complete;
    if (grammar_)
      complete = [this](const std::string& partial) { return !partial.empty() && grammar_->match(partial).matched; };
    stream_.emplace(*recognizer_, stream_options, std::move(complete));
    channel_ = static_cast<int>(param<std::int64_t>("channel"));
    mute_tail_ns_ = static_cast<std::int64_t>(param<double>("mute_tail_ms") * 1e6);

    utterance_ = publisher<beckon_msg_Utterance>("utterance");
    subscribe<beckon_msg_AudioChunk>("audio", [this](const beckon_msg_AudioChunk& c) { on_audio(c); });
    subscribe<beckon_msg_SpeakingState>("speaking", [this](const beckon_msg_SpeakingState& s) { on_speaking(s); });
    subscribe<beckon_msg_SoundDirection>("direction", [this](const beckon_msg_SoundDirection& d) { on_direction(d); });
    if (grammar_)
      log_info("grammar ", grammar_->name(), ": ", grammar_->vocabulary().size(), " words against ",
               recognizer_->background_vocabulary().size(), " background words");
    else
      log_info("spotting ", options.keyphrases.size(), " keyphrases");
  }

  void on_deactivate() override { stream_->reset(); }

  void on_cleanup() override {
    stream_.reset();
    recognizer_.reset();
    grammar_.reset();
  }

 private:
  void on_speaking(const beckon_msg_SpeakingState& state) {
    const bool was_speaking = speaking_;
    speaking_ = state.speaking;
    if (speaking_) {
      // What the microphone hears now is the robot: drop the utterance in progress.
      if (stream_->in_speech()) log_info("robot speaks: utterance in progress dropped");
      stream_->reset();
    } else if (was_speaking) {
      // Only the end of speaking starts the tail (the room still echoes); the latched "not
      // speaking" every new reader gets at start must not deafen the first words.
      muted_until_ns_ = now_ns() + mute_tail_ns_;
    }
  }

  void on_direction(const beckon_msg_SoundDirection& d) {
    // Sensor topics are not checked for NaN by the host; one would poison every later mean.
    if (!std::isfinite(d.azimuth) || !std::isfinite(d.confidence)) return;
    directions_.push_back({beckon::stamp_ns(d.header), d.azimuth, std::max(d.confidence, 1e-3)});
    while (directions_.size() > 2000) directions_.pop_front();  // about a minute at 31 windows/s
  }

  void on_audio(const beckon_msg_AudioChunk& chunk) {
    if (speaking_ || now_ns() < muted_until_ns_) {
      stream_->reset();
      return;
    }
    const std::string id(beckon::str(chunk.utterance_id));
    if (chunk.sample_rate != kModelRate || chunk.channels <= channel_) {
      if (id != bad_stream_) {
        bad_stream_ = id;
        if (chunk.sample_rate != kModelRate)
          log_error("audio of '", beckon::printable(id), "' is at ", chunk.sample_rate, " Hz; the acoustic model needs ",
                    kModelRate, " Hz (set rate: ", kModelRate, " on the audio source): ignored");
        else
          log_error("audio of '", beckon::printable(id), "' has ", chunk.channels, " channel(s); parameter channel is ",
                    channel_, ": ignored");
      }
      return;
    }
    bad_stream_.clear();
    if (id != stream_id_) {
      // A new stream: its positions start again and nothing carries over.
      stream_->reset();
      stream_id_ = id;
    }
    const std::size_t frames = chunk.samples._length / chunk.channels;
    mono_.resize(frames);
    for (std::size_t i = 0; i < frames; ++i) mono_[i] = chunk.samples._buffer[i * chunk.channels + channel_];
    anchors_.push_back({stream_->position(), beckon::stamp_ns(chunk.header)});
    while (anchors_.size() > 1000) anchors_.pop_front();
    for (const speech::StreamResult& r : stream_->feed(mono_)) publish(r);
    if (chunk.end_of_stream)
      if (auto r = stream_->end_utterance()) publish(*r);
  }

  std::int64_t host_time(std::uint64_t position) const {
    const TimeAnchor* best = nullptr;
    for (const TimeAnchor& a : anchors_)
      if (a.position <= position) best = &a;
    if (!best) return anchors_.empty() ? 0 : anchors_.front().stamp_ns;
    return best->stamp_ns + static_cast<std::int64_t>((position - best->position) * 1'000'000'000ull / kModelRate);
  }

  void publish(const speech::StreamResult& r) {
    const speech::Recognition& rec = r.recognition;
    if (rec.text.empty()) return;  // nothing in the grammar fits at all: not even "again, please"
    beckon::Sample<beckon_msg_Utterance> u;
    beckon::set_stamp(u->header, now_ns(), "");
    beckon::assign(u->text, rec.text);
    u->confidence = rec.confidence;
    beckon::assign(u->modality, "speech");
    beckon::assign(u->source, name());
    beckon::assign(u->utterance_id, stream_id_);
    u->speech_start_ns = host_time(r.speech_start_sample);
    u->speech_end_ns = host_time(r.speech_end_sample);
    if (grammar_) {
      const grammar::Match match = grammar_->match(rec.text);
      if (match.matched) {
        beckon::Slots slots;
        for (const grammar::Slot& slot : match.slots) slots.emplace_back(slot.name, slot.text());
        beckon::assign(u->slots, slots);
        beckon::assign(u->rule, match.rule);
        beckon::assign(u->tags, match.tags);
      }
    }
    beckon::assign(u->alternatives, rec.alternatives);
    assign_words(u->words, rec.words);
    if (const auto direction = direction_between(u->speech_start_ns, u->speech_end_ns)) {
      u->has_direction = true;
      u->direction = *direction;
    }
    log_info("heard '", beckon::printable(rec.text), "' confidence ", rec.confidence, " (margin ", rec.margin,
             rec.background_text.empty() ? "" : ", background '" + rec.background_text + "'", ")");
    if (!utterance_.publish(*u)) log_warn("could not publish an utterance");
  }

  static void assign_words(dds_sequence_beckon_msg_Word& seq, const std::vector<speech::RecognizedWord>& words) {
    seq._buffer = static_cast<beckon_msg_Word*>(dds_alloc(sizeof(beckon_msg_Word) * std::max<std::size_t>(1, words.size())));
    seq._maximum = seq._length = static_cast<std::uint32_t>(words.size());
    seq._release = true;
    for (std::size_t i = 0; i < words.size(); ++i) {
      beckon::assign(seq._buffer[i].text, words[i].text);
      seq._buffer[i].start = words[i].start_s;
      seq._buffer[i].end = words[i].end_s;
      seq._buffer[i].confidence = words[i].confidence;
    }
  }

  // Confidence-weighted circular mean of the directions measured while the person spoke.
  std::optional<double> direction_between(std::int64_t start_ns, std::int64_t end_ns) const {
    double s = 0, c = 0;
    for (const DirectionSample& d : directions_)
      if (d.stamp_ns >= start_ns - 100'000'000 && d.stamp_ns <= end_ns + 100'000'000) {
        s += d.weight * std::sin(d.azimuth);
        c += d.weight * std::cos(d.azimuth);
      }
    if (s == 0 && c == 0) return std::nullopt;
    return std::atan2(s, c);
  }

  std::optional<grammar::Grammar> grammar_;
  std::optional<speech::Recognizer> recognizer_;
  std::optional<speech::StreamRecognizer> stream_;
  beckon::Publisher<beckon_msg_Utterance> utterance_;
  int channel_ = 0;
  bool speaking_ = false;
  std::int64_t muted_until_ns_ = 0;
  std::int64_t mute_tail_ns_ = 0;
  std::string stream_id_;
  std::string bad_stream_;
  std::vector<std::int16_t> mono_;
  std::deque<TimeAnchor> anchors_;
  std::deque<DirectionSample> directions_;
};

BECKON_PLUGIN(SpeechPocketsphinx)
