// `beckon eval speech`: decodes every file of a labels list the way speech.pocketsphinx does
// (same endpointer, recogniser and confidence) and scores the result.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "beckon/audio/audio.hpp"
#include "beckon/grammar/grammar.hpp"
#include "beckon/json.hpp"
#include "beckon/plot/confusion.hpp"
#include "beckon/plot/stats.hpp"
#include "beckon/speech/recognizer.hpp"
#include "beckon/speech/stream.hpp"
#include "eval.hpp"

namespace beckon::eval {
namespace {

namespace fs = std::filesystem;

struct SpeechOptions {
  std::string grammar, labels, root, plot, model;
  bool json = false, verbose = false, calibrate = false, cold = false;
  double redecode_s = speech::RecognizerOptions{}.cold_redecode_s;
  double threshold = 0.5;
  int background = 100;
  int background_distance = speech::RecognizerOptions{}.background_min_distance;
  std::vector<double> calibration;  // SLOPE,OFFSET; empty: the plugin's
};

struct Item {
  std::string path;      // as written in the labels file
  std::string expected;  // normalised words
  bool expect_command;   // the grammar can say it
};

struct Outcome {
  std::string heard;       // best utterance's text ("" = nothing)
  double confidence = 0;
  double margin = 0;
  bool accepted = false;
  std::optional<double> latency_ms;
  bool correct_words = false;
};

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

// Two sentences mean the same command when the grammar gives them the same slots ("ten
// metres" = "ten meters"); without slots, when the words are the same.
bool same_meaning(const grammar::Grammar& g, const std::string& heard, const std::string& expected) {
  if (heard == expected) return true;
  const grammar::Match a = g.match(heard), b = g.match(expected);
  if (!a.matched || !b.matched || a.slots.empty()) return false;
  if (a.slots.size() != b.slots.size()) return false;
  for (std::size_t i = 0; i < a.slots.size(); ++i)
    if (a.slots[i].name != b.slots[i].name || a.slots[i].text() != b.slots[i].text()) return false;
  return true;
}

// Logistic regression of "the heard words are right" on the margin, by Newton's method with a
// small ridge so that a nearly separable set still gives a finite slope.
std::pair<double, double> fit_calibration(const std::vector<std::pair<double, bool>>& samples) {
  double a = 0.0, b = 0;
  const double ridge = 1.0;
  for (int iteration = 0; iteration < 500; ++iteration) {
    double g0 = ridge * a, g1 = 0, h00 = ridge, h01 = 0, h11 = 1e-6;
    for (const auto& [raw, y] : samples) {
      const double x = std::clamp(raw, -50.0, 50.0);
      const double p = 1 / (1 + std::exp(-(a * x + b)));
      const double w = p * (1 - p);
      g0 += (p - (y ? 1 : 0)) * x;
      g1 += p - (y ? 1 : 0);
      h00 += w * x * x;
      h01 += w * x;
      h11 += w;
    }
    const double det = h00 * h11 - h01 * h01;
    if (std::abs(det) < 1e-12) break;
    // Saturated starting points give a nearly flat Hessian and wild steps: keep steps small.
    a -= std::clamp((h11 * g0 - h01 * g1) / det, -0.5, 0.5);
    b -= std::clamp((h00 * g1 - h01 * g0) / det, -2.0, 2.0);
  }
  return {a, b};
}

// The labels file: "relative/path<TAB>expected words" per line.
std::vector<Item> read_labels(const std::string& labels_path, const grammar::Grammar& g) {
  std::ifstream labels(labels_path);
  if (!labels) throw std::invalid_argument(labels_path + ": cannot read the labels file");
  std::vector<Item> items;
  std::string line;
  for (int number = 1; std::getline(labels, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto tab = line.find('\t');
    const std::string path = line.substr(0, tab);
    const std::string words = tab == std::string::npos ? "" : line.substr(tab + 1);
    if (path.empty()) throw std::invalid_argument(labels_path + ":" + std::to_string(number) + ": no file path");
    const std::string expected = join(grammar::normalize_words(words));
    items.push_back({path, expected, !expected.empty() && g.match(expected).matched});
  }
  if (items.empty()) throw std::invalid_argument(labels_path + ": no files listed");
  return items;
}

speech::RecognizerOptions recognizer_options(const SpeechOptions& opt, const grammar::Grammar& g) {
  speech::RecognizerOptions options;
  const fs::path model_dir = opt.model.empty() ? speech::default_model_dir() : fs::path(opt.model);
  options.acoustic_model = model_dir / "en-us";
  options.dictionary = model_dir / "cmudict-en-us.dict";
  options.language_model = model_dir / "en-us.lm.bin";
  options.jsgf = g.to_jsgf();
  options.grammar_words = g.vocabulary();
  options.background_words = opt.background;
  if (!opt.calibration.empty()) options.calibration = {opt.calibration[0], opt.calibration[1]};
  options.background_min_distance = opt.background_distance;
  options.cold_redecode_s = opt.redecode_s;
  return options;
}

// What decoding the readable files gave, in the order of the labels.
struct Decoded {
  std::vector<Item> items;  // the readable ones
  std::vector<Outcome> outcomes;
  std::vector<std::string> unreadable;
  std::vector<double> latencies;
  std::vector<std::pair<double, bool>> calibration_samples;
  double decode_s = 0, audio_s = 0;
  std::size_t background_words = 0;
};

Decoded decode_all(const SpeechOptions& opt, const grammar::Grammar& g, const std::vector<Item>& items) {
  const std::string& root = opt.root;
  const std::string& labels_path = opt.labels;
  const bool cold = opt.cold, verbose = opt.verbose, json = opt.json;
  const double threshold = opt.threshold;
  const speech::RecognizerOptions options = recognizer_options(opt, g);
  std::optional<speech::Recognizer> shared_recognizer(std::in_place, options);
  const auto complete = [&g](const std::string& partial) { return !partial.empty() && g.match(partial).matched; };
  Decoded d;
  std::vector<Outcome>& outcomes = d.outcomes;
  std::vector<std::string>& unreadable = d.unreadable;
  std::vector<Item>& scored = d.items;
  std::vector<double>& latencies = d.latencies;
  std::vector<std::pair<double, bool>>& calibration_samples = d.calibration_samples;
  double& decode_s = d.decode_s;
  double& audio_s = d.audio_s;
  const std::vector<std::int16_t> tail(16000 * 7 / 10, 0);  // a live microphone goes on after the words
  for (const Item& item : items) {
    const fs::path file = fs::path(root) / item.path;
    Outcome o;
    try {
      beckon::audio::Pcm16 pcm = beckon::audio::read_audio_file(file);
      if (pcm.channels != 1) pcm = beckon::audio::downmix_to_mono(pcm);
      if (pcm.sample_rate != 16000) pcm = beckon::audio::resample(pcm, 16000);
      audio_s += pcm.duration_s();
      if (cold) shared_recognizer.emplace(options);
      speech::StreamRecognizer stream(*shared_recognizer, {}, complete);
      std::vector<speech::StreamResult> results;
      const auto started = std::chrono::steady_clock::now();
      const std::span<const std::int16_t> all(pcm.samples);
      for (std::size_t i = 0; i < all.size(); i += 320)
        for (auto& r : stream.feed(all.subspan(i, std::min<std::size_t>(320, all.size() - i))))
          results.push_back(std::move(r));
      for (std::size_t i = 0; i < tail.size() && stream.in_speech(); i += 320)
        for (auto& r : stream.feed(std::span<const std::int16_t>(tail).subspan(i, 320))) results.push_back(std::move(r));
      if (auto r = stream.end_utterance()) results.push_back(std::move(*r));
      decode_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      // The file's answer is its most confident utterance.
      const speech::StreamResult* best = nullptr;
      for (const auto& r : results)
        if (!r.recognition.text.empty() && (!best || r.recognition.confidence > best->recognition.confidence)) best = &r;
      if (best) {
        o.heard = join(grammar::normalize_words(best->recognition.text));
        o.confidence = best->recognition.confidence;
        o.margin = best->recognition.margin;
        o.accepted = o.confidence >= threshold && g.match(o.heard).matched;
        o.correct_words = item.expect_command && same_meaning(g, o.heard, item.expected);
        calibration_samples.emplace_back(o.margin, o.correct_words);
        const double hang_ms = static_cast<double>(best->decided_sample - best->speech_end_sample) / 16.0;
        o.latency_ms = hang_ms + best->finish_ms;
        if (o.accepted) latencies.push_back(*o.latency_ms);
      }
    } catch (const beckon::audio::AudioError& e) {
      // One bad recording does not end the evaluation: it is named and left out of the scores.
      std::cerr << "beckon eval speech: " << labels_path << ": skipped " << item.path << ": " << e.what() << "\n";
      unreadable.push_back(item.path);
      continue;
    }
    if (verbose && !json)
      std::printf("%s\texpected '%s'\theard '%s'\tconfidence %.3f\tmargin %.2f\t%s\n", item.path.c_str(),
                  item.expected.c_str(), o.heard.c_str(), o.confidence, o.margin, o.accepted ? "accepted" : "rejected");
    outcomes.push_back(o);
    scored.push_back(item);
  }
  d.background_words = shared_recognizer->background_vocabulary().size();
  if (d.items.empty()) throw std::invalid_argument(labels_path + ": none of the listed files could be read");
  return d;
}

// Scores, the report (JSON or text) and the confusion picture.
int report(const SpeechOptions& opt, const Decoded& d) {
  const std::vector<Item>& items = d.items;
  const std::vector<Outcome>& outcomes = d.outcomes;
  const std::vector<std::string>& unreadable = d.unreadable;
  const std::vector<double>& latencies = d.latencies;
  const double decode_s = d.decode_s, audio_s = d.audio_s;
  const double threshold = opt.threshold;
  const bool json = opt.json, calibrate = opt.calibrate;
  const std::string& plot_path = opt.plot;
  const std::string& labels_path = opt.labels;
  const auto& calibration_samples = d.calibration_samples;
  int correct = 0, false_accepts = 0, false_rejects = 0, substitutions = 0, in_grammar = 0;
  std::vector<std::string> rows, cols;
  std::map<std::pair<std::string, std::string>, int> confusion;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Item& it = items[i];
    const Outcome& o = outcomes[i];
    in_grammar += it.expect_command ? 1 : 0;
    if (it.expect_command) {
      if (o.accepted && o.correct_words) ++correct;
      else if (o.accepted) ++false_accepts, ++substitutions;
      else ++false_rejects;
    } else {
      if (o.accepted) ++false_accepts;
      else ++correct;
    }
    const std::string row = it.expected.empty() ? "(silence)" : it.expected;
    const std::string col = o.accepted ? o.heard : "(rejected)";
    if (std::find(rows.begin(), rows.end(), row) == rows.end()) rows.push_back(row);
    if (std::find(cols.begin(), cols.end(), col) == cols.end()) cols.push_back(col);
    ++confusion[{row, col}];
  }
  // Commands first, in the grammar's order of appearance; rejections last.
  std::stable_sort(cols.begin(), cols.end(), [](const std::string& a, const std::string& b) {
    return (a != "(rejected)") && (b == "(rejected)");
  });
  const double n = static_cast<double>(items.size());
  const double rtf = audio_s > 0 ? decode_s / audio_s : 0;
  const double p50 = beckon::plot::percentile(latencies, 0.5), p95 = beckon::plot::percentile(latencies, 0.95);

  Json report = Json::object();
  report["n"] = Json(static_cast<std::int64_t>(items.size()));
  report["correct"] = Json(static_cast<std::int64_t>(correct));
  report["accuracy"] = Json(correct / n);
  report["false_accepts"] = Json(static_cast<std::int64_t>(false_accepts));
  report["false_accept_rate"] = Json(false_accepts / n);
  report["false_rejects"] = Json(static_cast<std::int64_t>(false_rejects));
  report["substitutions"] = Json(static_cast<std::int64_t>(substitutions));
  report["in_grammar"] = Json(static_cast<std::int64_t>(in_grammar));
  report["out_of_grammar"] = Json(static_cast<std::int64_t>(items.size()) - in_grammar);
  report["threshold"] = Json(threshold);
  report["background_words"] = Json(static_cast<std::int64_t>(d.background_words));
  report["rtf"] = Json(rtf);
  report["latency_ms_p50"] = Json(p50);
  report["latency_ms_p95"] = Json(p95);
  report["audio_s"] = Json(audio_s);
  Json skipped = Json::array();
  for (const std::string& path : unreadable) skipped.push_back(Json(path));
  report["unreadable"] = std::move(skipped);
  Json matrix = Json::object();
  for (const std::string& r : rows) {
    Json row = Json::object();
    for (const std::string& c : cols)
      if (const auto it = confusion.find({r, c}); it != confusion.end()) row[c] = Json(static_cast<std::int64_t>(it->second));
    matrix[r] = std::move(row);
  }
  report["confusion"] = std::move(matrix);
  if (calibrate) {
    const auto [slope, offset] = fit_calibration(calibration_samples);
    Json c = Json::object();
    c["slope"] = Json(slope);
    c["offset"] = Json(offset);
    report["calibration"] = std::move(c);
  }

  if (!plot_path.empty()) {
    std::vector<std::vector<int>> counts(rows.size(), std::vector<int>(cols.size(), 0));
    for (std::size_t r = 0; r < rows.size(); ++r)
      for (std::size_t c = 0; c < cols.size(); ++c)
        if (const auto it = confusion.find({rows[r], cols[c]}); it != confusion.end()) counts[r][c] = it->second;
    char title[160];
    std::snprintf(title, sizeof title, "%s: accuracy %.1f%%, false accepts %d, false rejects %d (n=%d)",
                  fs::path(labels_path).parent_path().filename().c_str(), 100.0 * correct / n, false_accepts,
                  false_rejects, static_cast<int>(items.size()));
    beckon::plot::write_confusion_png(plot_path, title, rows, cols, counts);
  }

  if (json) {
    std::cout << json::dump(report) << "\n";
    return 0;
  }
  if (!unreadable.empty()) std::printf("%zu unreadable file(s) skipped (named on stderr)\n", unreadable.size());
  std::printf("n %d, in grammar %d, out of grammar %d\n", static_cast<int>(items.size()), in_grammar,
              static_cast<int>(items.size()) - in_grammar);
  std::printf("correct %d, accuracy %.1f %%\n", correct, 100.0 * correct / n);
  std::printf("false accepts %d (%.1f %%; %d wrong commands), false rejects %d\n", false_accepts,
              100.0 * false_accepts / n, substitutions, false_rejects);
  std::printf("real-time factor %.4f (%.1f s of audio)\n", rtf, audio_s);
  std::printf("end of speech -> intent: p50 %.1f ms, p95 %.1f ms (%zu commands)\n", p50, p95, latencies.size());
  if (calibrate)
    std::printf("calibration fit on this set: slope %.4f, offset %.4f\n", json::to_double(report["calibration"]["slope"]),
                json::to_double(report["calibration"]["offset"]));
  std::printf("\nconfusion (rows: expected, columns: recognised)\n%-12s", "");
  for (const std::string& c : cols) std::printf(" %10.10s", c.c_str());
  std::printf("\n");
  for (const std::string& r : rows) {
    std::printf("%-12.12s", r.c_str());
    for (const std::string& c : cols) {
      const auto it = confusion.find({r, c});
      std::printf(" %10d", it == confusion.end() ? 0 : it->second);
    }
    std::printf("\n");
  }
  return 0;
}


int run_speech(SpeechOptions opt) {
  try {
    if (opt.root.empty()) opt.root = fs::path(opt.labels).parent_path().string();
    if (opt.root.empty()) opt.root = ".";
    const grammar::Grammar g = grammar::Grammar::load(opt.grammar);
    const std::vector<Item> items = read_labels(opt.labels, g);
    return report(opt, decode_all(opt, g, items));
  } catch (const grammar::GrammarError& e) {
    for (const auto& diagnostic : e.diagnostics()) std::cerr << diagnostic.str() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "beckon eval speech: " << e.what() << "\n";
  }
  return cli::kBadInput;
}

}  // namespace

void add_speech(CLI::App& eval, std::vector<Evaluator>& out) {
  auto o = std::make_shared<SpeechOptions>();
  CLI::App* cmd = cli::subcommand(
      eval, "speech", "--grammar GRAMMAR --labels LABELS.tsv [--root DIR] [--json] [--plot PNG] [options]",
      "Decodes every file in LABELS.tsv (\"relative/path<TAB>expected words\", paths relative to --root,\n"
      "default the labels file's folder) with speech.pocketsphinx's endpointer, grammar decoder and\n"
      "confidence, and compares with the expected words. An expected text the grammar cannot produce,\n"
      "or an empty one, means the right answer is a rejection. Prints n, correct, accuracy, false\n"
      "accepts (a command where none was said, or the wrong command), false rejects, the confusion\n"
      "matrix, the real-time factor and the latency from end of speech to intent (p50, p95).\n"
      "A listed file that cannot be read (missing, corrupt, truncated, unsupported format) is named on\n"
      "stderr, left out of the scores and listed under \"unreadable\".\n"
      "Exit codes: 0 done, 2 bad input (grammar error, unreadable labels, no readable file).");
  cmd->add_option("--grammar", o->grammar, "JSGF grammar the deployment decodes with")->required();
  cmd->add_option("--labels", o->labels, "labels file (TSV)")->required();
  cmd->add_option("--root", o->root, "folder the labels' paths are relative to");
  cmd->add_flag("--json", o->json, "print exactly one JSON object instead of the report");
  cmd->add_option("--plot", o->plot, "write the confusion matrix as a PNG picture")->type_name("PNG");
  cmd->add_option("--threshold", o->threshold, "confidence needed for a command (as speech.pocketsphinx)")->check(cli::between(0, 1));
  cmd->add_option("--background", o->background, "background words competing with the grammar (0 = none)")->check(cli::at_least(0));
  cmd->add_option("--background-distance", o->background_distance, "phone edits a background word keeps from grammar words")
      ->check(cli::at_least(0));
  cmd->add_option("--calibration", o->calibration, "the confidence map to use (default: speech.pocketsphinx's)")
      ->type_name("SLOPE,OFFSET")
      ->delimiter(',')
      ->expected(2)
      ->check(cli::kFinite);
  cmd->add_option("--model", o->model, "pocketsphinx model folder (default: the installed en-us model)");
  cmd->add_flag("--verbose", o->verbose, "one line per file");
  cmd->add_flag("--calibrate", o->calibrate, "also fit the confidence map (logistic regression on this set) and print it");
  cmd->add_flag("--cold", o->cold,
                "a fresh recogniser per file: every file is the first utterance after a start (by default one\n"
                "recogniser hears them all, its cepstral mean adapting as live)");
  cmd->add_option("--redecode", o->redecode_s,
                  "decode utterances twice until S s of audio were heard (the plugin's cold_redecode; 0 = never)")
      ->type_name("S")
      ->check(cli::at_least(0));
  out.push_back({cmd, [o] { return run_speech(*o); }});
}

}  // namespace beckon::eval
