// output.espeak: speaks the robot's replies with the espeak-ng library, either into one WAV file
// per sentence ("file") or to the sound device ("device"), and publishes a latched speaking
// state so recognisers can ignore the robot's own voice.
//
// espeak-ng keeps all of its state in process-wide globals (one output mode, one voice, one
// callback), so every call into it goes through EspeakLease below, under one process-wide mutex.
#include <dlfcn.h>
#include <espeak-ng/speak_lib.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "beckon/audio/audio.hpp"
#include "beckon/plugin.hpp"

namespace {

namespace fs = std::filesystem;

enum class OutputMode { file, device };

const char* mode_name(OutputMode mode) { return mode == OutputMode::file ? "file" : "device"; }

// Samples of the sentence being synthesised; reached from espeak's C callback through
// g_collector, which only changes while g_espeak_mutex is held.
struct SampleCollector {
  std::vector<std::int16_t> samples;
  std::stop_token stop;
};

std::mutex g_espeak_mutex;          // guards every espeak call and the globals below
int g_espeak_users = 0;             // live EspeakLease objects
OutputMode g_espeak_mode = OutputMode::file;
int g_espeak_sample_rate = 0;       // what espeak_Initialize reported; 0 = not initialised
SampleCollector* g_collector = nullptr;

// espeak calls this from inside espeak_Synth (synchronous mode) or from its playback thread.
// Returning 1 aborts the sentence, which is how a deactivate cuts a long one short.
int on_synth(short* wav, int count, espeak_EVENT* /*events*/) {
  SampleCollector* collector = g_collector;
  if (!collector) return 0;
  if (collector->stop.stop_requested()) return 1;
  if (wav && count > 0) collector->samples.insert(collector->samples.end(), wav, wav + count);
  return 0;
}

// espeak-ng keeps an internal thread running until the process exits (see below), so neither
// libespeak-ng nor this plugin may be unmapped when the host closes the plugin library: mark the
// already-loaded library that contains `symbol` RTLD_NODELETE. The handle is deliberately kept.
void pin_loaded_library(const void* symbol) {
  Dl_info info{};
  if (dladdr(symbol, &info) && info.dli_fname)
    (void)dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
}

// One user of the process-wide espeak library. The first user of the process initialises it;
// it is never terminated: espeak_Terminate of espeak-ng 1.51 (Debian 12) deadlocks joining its
// internal fifo thread, so the library lives until the process exits, which frees it. Hence one
// output mode per process: every user must ask for the mode the first one chose.
class EspeakLease {
 public:
  explicit EspeakLease(OutputMode mode) {
    std::lock_guard lock(g_espeak_mutex);
    if (g_espeak_sample_rate > 0) {
      if (g_espeak_mode != mode)
        throw std::runtime_error(std::string("espeak-ng was initialised in '") + mode_name(g_espeak_mode) +
                                 "' mode in this process; one process has one mode");
    } else {
      const espeak_AUDIO_OUTPUT output = mode == OutputMode::file ? AUDIO_OUTPUT_SYNCHRONOUS : AUDIO_OUTPUT_PLAYBACK;
      // DONT_EXIT: without it, espeak-ng calls exit() when its data files are missing.
      const int rate = espeak_Initialize(output, 0, nullptr, espeakINITIALIZE_DONT_EXIT);
      if (rate <= 0)
        throw std::runtime_error(std::string("espeak_Initialize failed in '") + mode_name(mode) +
                                 "' mode (is espeak-ng-data installed?)");
      espeak_SetSynthCallback(&on_synth);
      pin_loaded_library(reinterpret_cast<const void*>(&espeak_Initialize));
      pin_loaded_library(reinterpret_cast<const void*>(&on_synth));
      g_espeak_mode = mode;
      g_espeak_sample_rate = rate;
    }
    ++g_espeak_users;
    sample_rate_ = g_espeak_sample_rate;
  }
  ~EspeakLease() {
    std::lock_guard lock(g_espeak_mutex);
    --g_espeak_users;
  }
  EspeakLease(const EspeakLease&) = delete;
  EspeakLease& operator=(const EspeakLease&) = delete;

  int sample_rate() const { return sample_rate_; }

  // Throws when espeak does not know the voice.
  static void select_voice(const std::string& voice, int rate, int pitch) {
    if (espeak_SetVoiceByName(voice.c_str()) != EE_OK)
      throw std::runtime_error("espeak-ng has no voice '" + voice + "' (espeak-ng --voices lists them)");
    espeak_SetParameter(espeakRATE, rate, 0);
    espeak_SetParameter(espeakPITCH, pitch, 0);
  }

  // Checks a voice now, so a bad config fails at configure rather than at the first sentence.
  void check_voice(const std::string& voice, int rate, int pitch) const {
    std::lock_guard lock(g_espeak_mutex);
    select_voice(voice, rate, pitch);
  }

  // Speaks one sentence with this voice. File mode: returns the samples. Device mode: returns
  // once playback has finished (or was cut short) with no samples.
  std::vector<std::int16_t> speak(const std::string& text, const std::string& voice, int rate, int pitch,
                                  std::stop_token stop) const {
    std::lock_guard lock(g_espeak_mutex);
    select_voice(voice, rate, pitch);  // the settings are global: another instance may have changed them
    SampleCollector collector{{}, stop};
    g_collector = &collector;
    const espeak_ERROR result = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0,
                                             espeakCHARS_UTF8, nullptr, nullptr);
    if (result == EE_OK && g_espeak_mode == OutputMode::device) espeak_Synchronize();
    g_collector = nullptr;
    if (result != EE_OK) throw std::runtime_error("espeak_Synth failed (code " + std::to_string(result) + ")");
    return std::move(collector.samples);
  }

 private:
  int sample_rate_ = 0;
};

// Is there anything espeak could play to? ALSA devices or a PulseAudio/PipeWire server.
bool sound_device_present() {
  std::error_code ec;
  if (fs::is_directory("/dev/snd", ec))
    for (const fs::directory_entry& e : fs::directory_iterator("/dev/snd", ec))
      if (e.path().filename().string().rfind("pcm", 0) == 0) return true;
  if (std::getenv("PULSE_SERVER")) return true;
  if (const char* runtime_dir = std::getenv("XDG_RUNTIME_DIR"))
    if (fs::exists(fs::path(runtime_dir) / "pulse" / "native", ec)) return true;
  return false;
}

bool blank(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c) != 0; });
}

// Sentences waiting for the worker, handed over from the executor thread.
class SentenceQueue {
 public:
  void push(std::string text) {
    {
      std::lock_guard lock(mutex_);
      sentences_.push_back(std::move(text));
    }
    ready_.notify_one();
  }
  // The next sentence, or nothing once stop is requested.
  std::optional<std::string> pop(std::stop_token stop) {
    std::unique_lock lock(mutex_);
    if (!ready_.wait(lock, stop, [&] { return !sentences_.empty(); })) return std::nullopt;
    std::string text = std::move(sentences_.front());
    sentences_.pop_front();
    return text;
  }
  void clear() {
    std::lock_guard lock(mutex_);
    sentences_.clear();
  }

 private:
  std::mutex mutex_;
  std::condition_variable_any ready_;
  std::deque<std::string> sentences_;
};

}  // namespace

class EspeakOutput : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "output.espeak",
        .kind = beckon::Kind::output,
        .version = "1.0.0",
        .description =
            "Speaks the robot's replies with the espeak-ng library: one WAV file per sentence "
            "(output: file) or the sound device (output: device); publishes a latched speaking "
            "state so recognisers can ignore the robot's own voice.",
        .license = "Apache-2.0",
        .params = {Param::string("voice", "en",
                                 "espeak-ng voice or language (espeak-ng --voices lists them)"),
                   Param::integer("rate", espeakRATE_NORMAL, "speaking rate")
                       .range(espeakRATE_MINIMUM, espeakRATE_MAXIMUM)
                       .unit("words/min"),
                   Param::integer("pitch", 50, "base pitch (50 = normal)").range(0, 99),
                   Param::string(
                       "output", "file",
                       "file: one WAV per sentence in wav_dir; device: play on the sound device "
                       "(falls back to file, with an error logged, when there is none)")
                       .one_of({"file", "device"}),
                   Param::path(
                       "wav_dir", "",
                       "folder for the WAV files (speech-000001.wav, ... counted from 1 at each "
                       "configure; existing ones are overwritten); empty = "
                       "<system temp dir>/beckon-espeak/<instance>"),
                   Param::boolean(
                       "publish_audio", true,
                       "file mode: also publish each sentence as one AudioChunk on port 'audio'")},
        .topics = {beckon::reads<std_msgs_msg_dds__String_>(
                       "say", "rt/beckon/say", beckon::Qos::command,
                       "sentences to speak, in order; blank ones are ignored"),
                   beckon::writes<beckon_msg_SpeakingState>(
                       "speaking", "beckon/speaking", beckon::Qos::state,
                       "true while a sentence is synthesised or played"),
                   beckon::writes<beckon_msg_AudioChunk>(
                       "audio", "beckon/speech_audio", beckon::Qos::sensor,
                       "file mode: each sentence as one mono chunk, "
                       "end_of_stream set, utterance_id = the text")}};
  }

  void on_configure() override {
    voice_ = param<std::string>("voice");
    rate_ = param<int>("rate");
    pitch_ = param<int>("pitch");
    publish_audio_ = param<bool>("publish_audio");
    const std::string wav_dir = param<std::string>("wav_dir");
    wav_dir_ = wav_dir.empty() ? fs::temp_directory_path() / "beckon-espeak" / name() : fs::path(wav_dir);

    mode_ = param<std::string>("output") == "device" ? OutputMode::device : OutputMode::file;
    if (mode_ == OutputMode::device && !sound_device_present()) {
      log_error("output 'device': no sound device (no /dev/snd/pcm*, no PulseAudio server); writing WAV "
                "files to ", wav_dir_.string(), " instead");
      mode_ = OutputMode::file;
    }
    if (mode_ == OutputMode::device) {
      try {
        espeak_.emplace(OutputMode::device);
      } catch (const std::exception& e) {
        log_error("output 'device': ", e.what(), "; writing WAV files to ", wav_dir_.string(), " instead");
        mode_ = OutputMode::file;
      }
    }
    if (!espeak_) espeak_.emplace(OutputMode::file);
    espeak_->check_voice(voice_, rate_, pitch_);
    if (mode_ == OutputMode::file) fs::create_directories(wav_dir_);

    speaking_ = publisher<beckon_msg_SpeakingState>("speaking");
    audio_ = publisher<beckon_msg_AudioChunk>("audio");
    subscribe<std_msgs_msg_dds__String_>("say", [this](const std_msgs_msg_dds__String_& msg) {
      const std::string text(beckon::str(msg.data_));
      if (blank(text)) {
        log_debug("blank sentence ignored");
        return;
      }
      sentences_.push(text);
    });
    wav_counter_ = 0;
    chunk_sequence_ = 0;
    log_info("espeak-ng ", mode_name(mode_), " mode at ", espeak_->sample_rate(), " Hz, voice '", voice_,
             "'", mode_ == OutputMode::file ? ", WAV files in " + wav_dir_.string() : std::string());
  }

  void on_activate() override {
    publish_speaking(false, "");  // latched: late joiners learn the robot is quiet
    worker_ = std::jthread([this](std::stop_token stop) { work(stop); });
  }

  void on_deactivate() override { stop_worker(); }

  void on_cleanup() override { release_espeak(); }
  void on_shutdown() override { release_espeak(); }
  bool on_error() override {
    release_espeak();
    return true;
  }

 private:
  // Runs on the worker thread: speaks queued sentences until stop is requested. Anything that
  // must touch the bus is handed to the executor with post().
  void work(std::stop_token stop) {
    while (const std::optional<std::string> text = sentences_.pop(stop)) {
      post([this, t = *text] { publish_speaking(true, t); });
      try {
        std::vector<std::int16_t> samples = espeak_->speak(*text, voice_, rate_, pitch_, stop);
        if (stop.stop_requested()) {
          post([this, t = *text] { log_info("cut short: '", beckon::printable(t), "'"); });
        } else if (mode_ == OutputMode::file) {
          const fs::path file = next_wav_file();
          beckon::audio::write_wav(file, {static_cast<std::uint32_t>(espeak_->sample_rate()), 1, samples});
          post([this, t = *text, file, s = std::move(samples)] { finish_file(t, file, s); });
        }
      } catch (const std::exception& e) {
        // One failed sentence is logged; the next may well work (a full disk gets freed, ...).
        post([this, t = *text, why = std::string(e.what())] {
          log_error("could not speak '", beckon::printable(t), "': ", why);
        });
      }
      post([this, t = *text] { publish_speaking(false, t); });
    }
  }

  fs::path next_wav_file() {
    std::ostringstream name;
    name << "speech-" << std::setw(6) << std::setfill('0') << ++wav_counter_ << ".wav";
    return wav_dir_ / name.str();
  }

  // Executor thread, after the file is complete.
  void finish_file(const std::string& text, const fs::path& file, const std::vector<std::int16_t>& samples) {
    log_info("spoke '", beckon::printable(text), "' -> ", file.string());
    if (!publish_audio_ || samples.empty()) return;
    beckon::Sample<beckon_msg_AudioChunk> chunk;
    beckon::set_stamp(chunk->header, now_ns(), "");
    chunk->sample_rate = static_cast<std::uint32_t>(espeak_->sample_rate());
    chunk->channels = 1;
    auto& seq = chunk->samples;
    seq._buffer = static_cast<std::int16_t*>(dds_alloc(sizeof(std::int16_t) * samples.size()));
    seq._maximum = seq._length = static_cast<std::uint32_t>(samples.size());
    seq._release = true;
    std::copy(samples.begin(), samples.end(), seq._buffer);
    chunk->sequence = chunk_sequence_++;
    beckon::assign(chunk->source, name());
    chunk->end_of_stream = true;
    beckon::assign(chunk->utterance_id, text);
    if (!audio_.publish(*chunk)) log_warn("could not publish the speech audio");
  }

  void publish_speaking(bool speaking, const std::string& text) {
    beckon::Sample<beckon_msg_SpeakingState> state;
    beckon::set_stamp(state->header, now_ns(), "");
    state->speaking = speaking;
    beckon::assign(state->text, text);
    beckon::assign(state->source, name());
    if (speaking_.publish(*state)) is_speaking_ = speaking;
  }

  // Cuts the current sentence short, drops the queue, and leaves the latched state at false.
  void stop_worker() {
    if (worker_.joinable()) {
      worker_.request_stop();
      worker_.join();
    }
    sentences_.clear();
    if (is_speaking_) publish_speaking(false, "");
  }

  void release_espeak() {
    stop_worker();
    espeak_.reset();
  }

  std::string voice_;
  int rate_ = espeakRATE_NORMAL;
  int pitch_ = 50;
  bool publish_audio_ = true;
  fs::path wav_dir_;
  OutputMode mode_ = OutputMode::file;
  std::optional<EspeakLease> espeak_;
  beckon::Publisher<beckon_msg_SpeakingState> speaking_;
  beckon::Publisher<beckon_msg_AudioChunk> audio_;
  bool is_speaking_ = false;            // last state published (executor thread)
  std::uint64_t wav_counter_ = 0;       // worker thread while active
  std::uint64_t chunk_sequence_ = 0;    // executor thread
  SentenceQueue sentences_;
  std::jthread worker_;  // last: stopped and joined before anything it uses is destroyed
};

BECKON_PLUGIN(EspeakOutput)
