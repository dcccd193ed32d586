#include "beckon/speech/recognizer.hpp"

#include <pocketsphinx.h>
#include <ckd_alloc.h>
#include <fsg_model.h>
#include <jsgf.h>
#include <ngram_model.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <utility>

namespace beckon::speech {

double Calibration::operator()(double margin) const {
  return 1.0 / (1.0 + std::exp(-(slope * margin + offset)));
}

std::filesystem::path default_model_dir() {
  if (const char* dir = std::getenv("BECKON_POCKETSPHINX_MODEL"); dir && *dir) return dir;
  return "/usr/share/pocketsphinx/model/en-us";
}

namespace {

struct DecoderFree {
  void operator()(ps_decoder_t* ps) const { ps_free(ps); }
};
using DecoderPtr = std::unique_ptr<ps_decoder_t, DecoderFree>;
struct ConfigFree {
  void operator()(cmd_ln_t* c) const { cmd_ln_free_r(c); }
};
using ConfigPtr = std::unique_ptr<cmd_ln_t, ConfigFree>;
struct NbestFree {
  void operator()(ps_nbest_t* n) const { ps_nbest_free(n); }
};

struct JsgfFree {
  void operator()(jsgf_t* j) const { jsgf_grammar_free(j); }
};
struct FsgFree {
  void operator()(fsg_model_t* f) const { fsg_model_free(f); }
};
struct CkdFree {
  void operator()(char* p) const { ckd_free(p); }
};

// Whether the dictionary knows the word (ps_lookup_word hands back a copy to free).
bool in_dictionary(ps_decoder_t* ps, const std::string& word) {
  return std::unique_ptr<char, CkdFree>(ps_lookup_word(ps, word.c_str())) != nullptr;
}

// ps_set_jsgf_string of pocketsphinx 5prealpha never frees the parsed grammar (a leak per
// call), so the grammar is parsed, compiled and freed here; the search keeps its own FSG.
bool set_jsgf(ps_decoder_t* ps, const char* name, const std::string& text) {
  const std::unique_ptr<jsgf_t, JsgfFree> jsgf(jsgf_parse_string(text.c_str(), nullptr));
  if (!jsgf) return false;
  jsgf_rule_t* rule = nullptr;
  for (jsgf_rule_iter_t* it = jsgf_rule_iter(jsgf.get()); it; it = jsgf_rule_iter_next(it))
    if (jsgf_rule_public(jsgf_rule_iter_rule(it))) {
      rule = jsgf_rule_iter_rule(it);
      jsgf_rule_iter_free(it);
      break;
    }
  if (!rule) return false;
  const float lw = static_cast<float>(cmd_ln_float_r(ps_get_config(ps), "-lw"));
  const std::unique_ptr<fsg_model_t, FsgFree> fsg(jsgf_build_fsg(jsgf.get(), rule, ps_get_logmath(ps), lw));
  return fsg && ps_set_fsg(ps, name, fsg.get()) >= 0;
}

// Word -> every pronunciation, from a CMU-format dictionary ("word(2) PH ON ES").
using Pronunciations = std::map<std::string, std::set<std::string>>;

Pronunciations parse_dictionary(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw SpeechError("cannot read the pronunciation dictionary " + file.string());
  Pronunciations out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string word, phone, phones;
    if (!(fields >> word)) continue;
    if (const auto paren = word.find('('); paren != std::string::npos && paren > 0) word.resize(paren);
    while (fields >> phone) phones += (phones.empty() ? "" : " ") + phone;
    if (!phones.empty()) out[word].insert(phones);
  }
  return out;
}

// Read once per process and file, like the language model below: the en-us dictionary has
// 130 000 lines and every configure (the conformance kit configures ten times) needs it.
const Pronunciations& read_dictionary(const std::filesystem::path& file) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, Pronunciations> cache;
  const std::lock_guard lock(mutex);
  if (const auto it = cache.find(file); it != cache.end()) return it->second;
  return cache.emplace(file, parse_dictionary(file)).first->second;
}

// Words of the language model, most frequent first. Read once per process and model: the
// LM is tens of megabytes and a deployment may configure several recognisers.
const std::vector<std::string>& ranked_words(const std::filesystem::path& lm_file) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, std::vector<std::string>> cache;
  const std::lock_guard lock(mutex);
  if (const auto it = cache.find(lm_file); it != cache.end()) return it->second;
  logmath_t* logmath = logmath_init(1.0001, 0, 0);
  ngram_model_t* lm = ngram_model_read(nullptr, lm_file.c_str(), NGRAM_AUTO, logmath);
  if (!lm) {
    logmath_free(logmath);
    throw SpeechError("cannot read the language model " + lm_file.string());
  }
  std::vector<std::pair<std::int32_t, std::string>> scored;
  const std::uint32_t unigrams = ngram_model_get_counts(lm)[0];
  for (std::uint32_t id = 0; id < unigrams; ++id) {
    const char* word = ngram_word(lm, static_cast<std::int32_t>(id));
    if (!word || word[0] == '<') continue;
    scored.emplace_back(ngram_probv(lm, word, nullptr), word);
  }
  ngram_model_free(lm);
  logmath_free(logmath);
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<std::string> words;
  for (auto& [score, word] : scored) words.push_back(std::move(word));
  return cache.emplace(lm_file, std::move(words)).first->second;
}

std::vector<std::string> phones_of(const std::string& pronunciation) {
  std::vector<std::string> out;
  std::istringstream in(pronunciation);
  std::string p;
  while (in >> p) out.push_back(p);
  return out;
}

// Edit distance between two phone sequences (insertions, deletions, substitutions).
std::size_t phone_distance(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

bool plain_word(const std::string& w) {
  if (w.empty() || !std::islower(static_cast<unsigned char>(w[0]))) return false;
  return std::all_of(w.begin(), w.end(), [](char c) { return std::islower(static_cast<unsigned char>(c)) || c == '\''; });
}

ConfigPtr make_config(const RecognizerOptions& o) {
  const std::string hmm = (o.acoustic_model).string();
  const std::string dict = o.dictionary.string();
  const std::string rate = std::to_string(o.sample_rate);
  // -remove_silence no: the endpointer already cut the utterance, and pocketsphinx's own VAD
  // keeps state across utterances, so the same audio would be scored differently each time.
  // -cmn live: audio arrives in pieces; the model's batch mean would need the whole utterance.
  std::vector<std::string> args = {"-hmm", hmm, "-dict", dict, "-samprate", rate, "-remove_silence", "no",
                                   "-cmn", "live", "-logfn", "/dev/null"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  ConfigPtr config(cmd_ln_parse_r(nullptr, ps_args(), static_cast<int>(argv.size()), argv.data(), FALSE));
  if (!config) throw SpeechError("pocketsphinx rejected its configuration (model " + hmm + ")");
  return config;
}

DecoderPtr make_decoder(const RecognizerOptions& o) {
  if (!std::filesystem::is_directory(o.acoustic_model))
    throw SpeechError("acoustic model folder not found: " + o.acoustic_model.string() +
                      " (Debian: apt install pocketsphinx-en-us)");
  if (!std::filesystem::is_regular_file(o.dictionary))
    throw SpeechError("pronunciation dictionary not found: " + o.dictionary.string());
  const ConfigPtr config = make_config(o);
  DecoderPtr ps(ps_init(config.get()));  // the decoder keeps its own reference to the config
  if (!ps) throw SpeechError("pocketsphinx could not load the acoustic model " + o.acoustic_model.string());
  return ps;
}

// pocketsphinx scores are log base 1.0001; hypotheses report them relative to no fixed zero,
// so only differences between searches over the same frames mean anything.
struct Decoded {
  std::string text;
  std::int32_t score = 0;
  int speech_frames = 0;
  std::vector<RecognizedWord> words;
};

Decoded read_result(ps_decoder_t* ps, double frame_s, int first_frame) {
  Decoded d;
  std::int32_t score = 0;
  const char* hyp = ps_get_hyp(ps, &score);
  d.text = hyp ? hyp : "";
  d.score = score;
  logmath_t* logmath = ps_get_logmath(ps);
  for (ps_seg_t* seg = ps_seg_iter(ps); seg; seg = ps_seg_next(seg)) {
    const char* word = ps_seg_word(seg);
    // Fillers, silence and the grammar's empty transitions are not words.
    if (!word || word[0] == '<' || word[0] == '[' || std::string_view(word) == "sil" || std::string_view(word) == "(NULL)")
      continue;
    int start = 0, end = 0;
    ps_seg_frames(seg, &start, &end);
    std::int32_t ascr = 0, lscr = 0, lback = 0;
    const std::int32_t posterior = ps_seg_prob(seg, &ascr, &lscr, &lback);
    d.speech_frames += end - start + 1;
    std::string text = word;
    if (const auto paren = text.find('('); paren != std::string::npos && paren > 0) text.resize(paren);
    const double start_s = std::max(0, start - first_frame) * frame_s;
    end -= first_frame;
    // Segments may share their boundary frame: a word ends where the next begins.
    if (!d.words.empty() && d.words.back().end_s > start_s) d.words.back().end_s = start_s;
    d.words.push_back({text, start_s, std::max(start_s + frame_s, (end + 1) * frame_s),
                       std::clamp(logmath_exp(logmath, posterior), 0.0, 1.0)});
  }
  return d;
}

}  // namespace

struct Recognizer::Impl {
  RecognizerOptions options;
  DecoderPtr grammar;     // grammar search, or the keyword search in keyword mode
  std::vector<std::string> background_words;
  std::set<std::string> background_set;
  std::uint64_t samples_fed = 0;  // since the decoder's stream began
  int first_frame = 0;            // stream frame at which the utterance began
  double decoded_s = 0;           // audio decoded so far (the mean is cold below cold_redecode_s)
  std::vector<std::int16_t> utterance;  // this utterance's audio, kept while the mean is cold
  bool cold() const { return decoded_s < options.cold_redecode_s && options.keyphrases.empty(); }

  bool in_utterance = false;

  void add_pronunciations(ps_decoder_t* ps) {
    for (std::size_t i = 0; i < options.pronunciations.size(); ++i) {
      const auto& [word, phones] = options.pronunciations[i];
      const bool last = i + 1 == options.pronunciations.size();
      if (ps_add_word(ps, word.c_str(), phones.c_str(), last ? TRUE : FALSE) < 0)
        throw SpeechError("cannot add the pronunciation '" + word + " = " + phones + "'");
    }
  }
};

Recognizer::Recognizer(const RecognizerOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = options;
  m.grammar = make_decoder(options);
  m.add_pronunciations(m.grammar.get());
  if (!options.keyphrases.empty()) {
    std::string keyfile_text;
    for (const std::string& phrase : options.keyphrases) {
      for (const std::string& word : [&] {
             std::vector<std::string> w;
             std::istringstream s(phrase);
             std::string x;
             while (s >> x) w.push_back(x);
             return w;
           }())
        if (!in_dictionary(m.grammar.get(), word))
          throw SpeechError("keyphrase word '" + word + "' is not in the pronunciation dictionary");
    }
    // One search per phrase would switch searches; pocketsphinx takes a list through a file.
    const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                       ("beckon-kws-" + std::to_string(reinterpret_cast<std::uintptr_t>(this)) + ".txt");
    {
      std::ofstream out(file);
      char threshold[64];
      std::snprintf(threshold, sizeof threshold, "%g", options.keyword_threshold);
      for (const std::string& phrase : options.keyphrases) out << phrase << " /" << threshold << "/\n";
    }
    const int rc = ps_set_kws(m.grammar.get(), "keywords", file.c_str());
    std::filesystem::remove(file);
    if (rc < 0 || ps_set_search(m.grammar.get(), "keywords") < 0)
      throw SpeechError("pocketsphinx rejected the keyphrase list");
    return;
  }

  if (options.jsgf.empty()) throw SpeechError("no grammar and no keyphrases");
  for (const std::string& word : options.grammar_words)
    if (!in_dictionary(m.grammar.get(), word))
      throw SpeechError("grammar word '" + word +
                        "' is not in the pronunciation dictionary; add it with the 'pronunciations' parameter");
  // The background: frequent English words that the grammar does not contain and that do not
  // sound like one of its words: at least background_min_distance phone edits from each
  // (homophones such as know/no, and near ones such as town/down, would steal real commands).
  const Pronunciations& dictionary = read_dictionary(options.dictionary);
  std::set<std::string> grammar_set(options.grammar_words.begin(), options.grammar_words.end());
  std::vector<std::vector<std::string>> grammar_sounds;
  for (const std::string& word : options.grammar_words)
    if (const auto it = dictionary.find(word); it != dictionary.end())
      for (const std::string& p : it->second) grammar_sounds.push_back(phones_of(p));
  for (const auto& [word, phones] : options.pronunciations) grammar_sounds.push_back(phones_of(phones));
  const auto too_close = [&](const std::string& pronunciation) {
    const std::vector<std::string> phones = phones_of(pronunciation);
    for (const auto& g : grammar_sounds)
      if (phone_distance(phones, g) < static_cast<std::size_t>(std::max(1, options.background_min_distance)))
        return true;
    return false;
  };
  const std::vector<std::string> no_words;
  for (const std::string& word : options.background_words > 0 ? ranked_words(options.language_model) : no_words) {
    if (static_cast<int>(m.background_words.size()) >= options.background_words) break;
    if (!plain_word(word) || grammar_set.count(word)) continue;
    const auto it = dictionary.find(word);
    if (it == dictionary.end()) continue;
    if (std::any_of(it->second.begin(), it->second.end(), too_close)) continue;
    m.background_words.push_back(word);
  }
  // One search over both: the grammar's sentences and any one background word compete in the
  // same lattice, so their scores are comparable (scores of separate searches are not:
  // pocketsphinx renormalises every frame).
  std::string jsgf = options.jsgf;
  const std::string root = "public <beckon_root>";
  const auto at = jsgf.find(root);
  if (at == std::string::npos) throw SpeechError("the grammar text has no public <beckon_root>");
  jsgf.replace(at, root.size(), "<beckon_root>");
  jsgf += "public <beckon_with_background> = <beckon_root> | <beckon_background>;\n<beckon_background> = (";
  for (std::size_t i = 0; i < m.background_words.size(); ++i) jsgf += (i ? " | " : "") + m.background_words[i];
  // The model's own noise and unintelligible-speech fillers, as words: a hiss or a cough has a
  // better place to go than the command that shares its fricative ("stop").
  for (const auto& [word, phone] : {std::pair{"beckon_noise", "+NSN+"}, std::pair{"beckon_babble", "+SPN+"}}) {
    if (ps_add_word(m.grammar.get(), word, phone, TRUE) < 0)
      throw SpeechError(std::string("the acoustic model has no ") + phone + " filler");
    jsgf += (jsgf.back() == '(' ? "" : " | ") + std::string(word);
    m.background_set.insert(word);
  }
  jsgf += ");\n";
  m.background_set.insert(m.background_words.begin(), m.background_words.end());
  if (!set_jsgf(m.grammar.get(), "grammar_with_background", jsgf) ||
      ps_set_search(m.grammar.get(), "grammar_with_background") < 0)
    throw SpeechError("pocketsphinx rejected the grammar with its background words");
}

Recognizer::~Recognizer() = default;
Recognizer::Recognizer(Recognizer&&) noexcept = default;
Recognizer& Recognizer::operator=(Recognizer&&) noexcept = default;

const std::vector<std::string>& Recognizer::background_vocabulary() const { return impl_->background_words; }

bool Recognizer::active() const { return impl_->in_utterance; }

void Recognizer::begin() {
  Impl& m = *impl_;
  if (m.in_utterance) abort();
  // One stream for the recogniser's life, so the cepstral mean keeps adapting to the microphone
  // across utterances (a new stream per utterance measured worse); segment frame numbers count
  // from the stream's start, so the utterance's first frame is remembered.
  if (ps_start_utt(m.grammar.get()) < 0) throw SpeechError("pocketsphinx could not start an utterance");
  m.first_frame = static_cast<int>(m.samples_fed / (m.options.sample_rate / 100));
  m.in_utterance = true;
}

void Recognizer::feed(std::span<const std::int16_t> mono) {
  Impl& m = *impl_;
  if (!m.in_utterance || mono.empty()) return;
  m.samples_fed += mono.size();
  if (m.cold()) m.utterance.insert(m.utterance.end(), mono.begin(), mono.end());
  if (ps_process_raw(m.grammar.get(), mono.data(), mono.size(), FALSE, FALSE) < 0)
    throw SpeechError("pocketsphinx failed to process audio");
}

std::string Recognizer::partial() const {
  if (!impl_->in_utterance) return {};
  std::int32_t score = 0;
  const char* hyp = ps_get_hyp(impl_->grammar.get(), &score);
  return hyp ? hyp : "";
}

void Recognizer::abort() {
  Impl& m = *impl_;
  if (!m.in_utterance) return;
  ps_end_utt(m.grammar.get());
  m.in_utterance = false;
  m.utterance.clear();
}

namespace {

bool any_word_in(const std::string& text, const std::set<std::string>& words) {
  std::istringstream in(text);
  std::string w;
  while (in >> w) {
    if (const auto paren = w.find('('); paren != std::string::npos && paren > 0) w.resize(paren);
    if (words.count(w)) return true;
  }
  return false;
}

}  // namespace

Recognition Recognizer::end() {
  Impl& m = *impl_;
  Recognition r;
  if (!m.in_utterance) return r;
  m.in_utterance = false;
  const double frame_s = 0.01;  // pocketsphinx's frame rate (-frate 100)
  ps_end_utt(m.grammar.get());
  if (!m.utterance.empty()) {
    // Cold mean: the pass above moved it towards this microphone; decode the same audio again.
    const std::vector<std::int16_t> audio = std::move(m.utterance);
    m.utterance.clear();
    if (ps_start_utt(m.grammar.get()) < 0) throw SpeechError("pocketsphinx could not start an utterance");
    m.first_frame = static_cast<int>(m.samples_fed / (m.options.sample_rate / 100));
    m.samples_fed += audio.size();
    if (ps_process_raw(m.grammar.get(), audio.data(), audio.size(), FALSE, FALSE) < 0)
      throw SpeechError("pocketsphinx failed to process audio");
    ps_end_utt(m.grammar.get());
    m.decoded_s += static_cast<double>(audio.size()) / m.options.sample_rate;
  }
  const Decoded best = read_result(m.grammar.get(), frame_s, m.first_frame);
  r.words = best.words;
  r.speech_frames = best.speech_frames;
  if (best.text.empty()) return r;  // nothing fits: confidence 0

  if (!m.options.keyphrases.empty()) {
    // Keyword mode: pocketsphinx's per-phrase threshold already decided; the report is the
    // detection's own posterior where pocketsphinx has one.
    // Several detections come space-separated (with a trailing space).
    r.text = best.text;
    while (!r.text.empty() && r.text.back() == ' ') r.text.pop_back();
    double top = 0;
    for (const RecognizedWord& w : r.words) top = std::max(top, w.confidence);
    r.confidence = top > 0 ? top : 1.0;
    return r;
  }

  // The n-best list ranks paths of one lattice: the best grammar sentence and the best
  // background word found there give the margin. A background word that does not even reach
  // the list leaves the margin at its cap.
  constexpr double kCap = 30;
  // Plain values with flags: GCC 12 misreads std::optional<int> here (maybe-uninitialized).
  std::int32_t grammar_score = 0, background_score = 0;
  bool have_grammar = false, have_background = false;
  std::string grammar_text;
  {
    std::unique_ptr<ps_nbest_t, NbestFree> nbest(ps_nbest(m.grammar.get()));
    int seen = 0;
    for (ps_nbest_t* it = nbest.get(); it && seen < 20; ++seen) {
      std::int32_t score = 0;
      const char* hyp = ps_nbest_hyp(it, &score);
      const std::string text = hyp ? hyp : "";
      if (!text.empty()) {
        if (any_word_in(text, m.background_set)) {
          if (!have_background) background_score = score, have_background = true, r.background_text = text;
        } else if (!have_grammar) {
          grammar_score = score;
          have_grammar = true;
          grammar_text = text;
        } else if (text != grammar_text && static_cast<int>(r.alternatives.size()) < m.options.nbest - 1 &&
                   std::find(r.alternatives.begin(), r.alternatives.end(), text) == r.alternatives.end()) {
          r.alternatives.push_back(text);
        }
      }
      if (have_grammar && have_background && static_cast<int>(r.alternatives.size()) >= m.options.nbest - 1) break;
      it = ps_nbest_next(it);
      if (!it) nbest.release();  // ps_nbest_next frees the iterator when it runs out
    }
  }
  const bool best_is_background = any_word_in(best.text, m.background_set);
  if (!best_is_background && grammar_text != best.text) {
    // The 1-best path is a grammar sentence the n-best walk ranked differently: trust the 1-best.
    grammar_text = best.text;
    have_grammar = false;
  }
  if (grammar_text.empty()) {
    // Only background paths: published as heard, never as a command.
    r.text = best.text;
    r.background_text = best.text;
    r.margin = -kCap;
  } else {
    r.text = grammar_text;
    const double frames = std::max(1, best.speech_frames);
    r.margin = (have_grammar && have_background)
                   ? std::clamp(static_cast<double>(grammar_score - background_score) / frames, -kCap, kCap)
                   : (best_is_background ? -kCap : kCap);
    if (best_is_background && r.margin > 0) r.margin = -r.margin;
  }
  r.confidence = m.options.calibration(r.margin);
  if (best_is_background) r.words.clear();  // the timings belong to the background path
  for (RecognizedWord& w : r.words) w.confidence = w.confidence > 0 ? std::min(w.confidence, r.confidence) : r.confidence;
  return r;
}

}  // namespace beckon::speech
