// pocketsphinx behind a small C++ interface: a grammar-constrained decoder, a background
// decoder that gives out-of-grammar speech somewhere better to go, and the confidence that
// compares the two. Used by the speech.pocketsphinx plugin and by `beckon eval speech`.
// pocketsphinx headers stay in recognizer.cpp.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace beckon::speech {

class SpeechError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Logistic map from the per-frame score margin (grammar path minus background path, in
// pocketsphinx log units per speech frame) to a probability of being right. See README.
struct Calibration {
  // Fitted by `beckon eval speech --calibrate` on the Speech Commands corpus (background 100);
  // 0.5 is reached at a margin of about +1.9. The fit on robotwords (0.0893, 1.163: 0.5 at -13)
  // let a burst of noise through as "stop" and is not used. docs/results.md has both runs.
  double slope = 0.1378;
  double offset = -0.2634;
  double operator()(double margin) const;
};

struct RecognizerOptions {
  std::filesystem::path acoustic_model;   // folder (pocketsphinx -hmm)
  std::filesystem::path dictionary;       // pronunciations (-dict)
  std::filesystem::path language_model;   // general English LM, ranks the background words
  std::string jsgf;                       // the grammar as one flat JSGF text (grammar mode)
  std::vector<std::string> grammar_words; // every word the grammar can say
  std::vector<std::string> keyphrases;    // keyword mode when not empty (no grammar then)
  double keyword_threshold = 1e-20;       // pocketsphinx's per-phrase detection threshold
  int background_words = 100;             // most frequent LM words competing with the grammar; 0 = none
  int background_min_distance = 3;       // phone edits a background word keeps from every grammar word
  Calibration calibration;
  int nbest = 5;
  std::vector<std::pair<std::string, std::string>> pronunciations;  // extra word -> "PH ON ES"
  int sample_rate = 16000;
  // Live cepstral mean normalisation starts from the model's mean, which is far from a new
  // microphone's: until this much audio has been decoded, each utterance is decoded twice, the
  // first pass only moving the mean. 0 = never.
  double cold_redecode_s = 5.0;
};

struct RecognizedWord {
  std::string text;
  double start_s = 0;  // from the first sample fed since begin()
  double end_s = 0;
  double confidence = 0;
};

struct Recognition {
  std::string text;                       // grammar (or keyword) hypothesis, may be empty
  double confidence = 0;                  // calibrated, 0..1
  double margin = 0;                      // per-frame margin the confidence came from
  std::string background_text;            // what the background decoder heard instead
  std::vector<RecognizedWord> words;
  std::vector<std::string> alternatives;  // further n-best texts, best first, without `text`
  int speech_frames = 0;                  // frames inside words (10 ms each)
};

class Recognizer {
 public:
  explicit Recognizer(const RecognizerOptions& options);
  ~Recognizer();
  Recognizer(Recognizer&&) noexcept;
  Recognizer& operator=(Recognizer&&) noexcept;

  void begin();                                  // start an utterance
  void feed(std::span<const std::int16_t> mono); // 16-bit mono at options.sample_rate
  std::string partial() const;                   // best grammar hypothesis so far
  Recognition end();                             // finish the utterance and score it
  void abort();                                  // drop the utterance in progress
  bool active() const;

  // The background vocabulary actually used (for the README and tests).
  const std::vector<std::string>& background_vocabulary() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The Debian en-us model paths (pocketsphinx-en-us), or the BECKON_POCKETSPHINX_MODEL folder.
std::filesystem::path default_model_dir();

}  // namespace beckon::speech
