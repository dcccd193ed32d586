// intent.keywords: utterance text -> intent by a word table from the config. No statistics, no
// guessing: an action is recognised when one of its phrases appears word for word.
#include <algorithm>
#include <array>
#include <charconv>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "beckon/plugin.hpp"

namespace {

using Words = std::vector<std::string>;

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_word_char(char c) {
  // Bytes >= 0x80 belong to UTF-8 letters: keep them inside words rather than splitting there.
  return (c >= 'a' && c <= 'z') || is_digit(c) || static_cast<unsigned char>(c) >= 0x80;
}

// Lower case words without punctuation. "Go forward 1.5m!" -> go, forward, 1.5, m. Apostrophes
// join ("let's" -> lets), a '.' between digits is a decimal point, and digits and letters that
// touch are split so "2m" reads like "2 m".
Words words_of(std::string_view text) {
  Words words;
  std::string word;
  const auto flush = [&] {
    if (!word.empty()) words.push_back(std::exchange(word, {}));
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c == '\'') continue;
    const bool decimal_point = c == '.' && !word.empty() && is_digit(word.back()) && i + 1 < text.size() &&
                               is_digit(text[i + 1]) && word.find('.') == std::string::npos;
    if (decimal_point) {
      word += c;
      continue;
    }
    if (!is_word_char(c)) {
      flush();
      continue;
    }
    if (!word.empty() && is_digit(word.back()) != is_digit(c) && word.back() != '.') flush();
    word += c;
  }
  flush();
  return words;
}

// True when phrase occurs in words as consecutive words.
bool contains(const Words& words, const Words& phrase) {
  if (phrase.empty() || phrase.size() > words.size()) return false;
  for (std::size_t i = 0; i + phrase.size() <= words.size(); ++i)
    if (std::equal(phrase.begin(), phrase.end(), words.begin() + static_cast<std::ptrdiff_t>(i))) return true;
  return false;
}

// A number at words[i]: digits ("2", "1.5") or words zero..twenty, the tens up to ninety and
// their compounds ("forty five"). Returns the value and how many words it took.
std::optional<std::pair<double, std::size_t>> number_at(const Words& words, std::size_t i) {
  static constexpr std::array<std::string_view, 21> kSmall = {
      "zero",    "one",     "two",       "three",    "four",    "five",    "six",
      "seven",   "eight",   "nine",      "ten",      "eleven",  "twelve",  "thirteen",
      "fourteen", "fifteen", "sixteen",  "seventeen", "eighteen", "nineteen", "twenty"};
  static constexpr std::array<std::string_view, 8> kTens = {"twenty", "thirty", "forty", "fifty",
                                                            "sixty",  "seventy", "eighty", "ninety"};
  const std::string& w = words[i];
  if (is_digit(w.front())) {
    double value = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), value);
    if (ec != std::errc() || end != w.data() + w.size()) return std::nullopt;
    return std::pair(value, std::size_t{1});
  }
  const auto index_in = [](const auto& table, std::string_view word) -> std::optional<std::size_t> {
    for (std::size_t k = 0; k < table.size(); ++k)
      if (table[k] == word) return k;
    return std::nullopt;
  };
  if (const auto tens = index_in(kTens, w)) {
    const double value = 20.0 + 10.0 * static_cast<double>(*tens);
    if (i + 1 < words.size())
      if (const auto ones = index_in(kSmall, words[i + 1]); ones && *ones >= 1 && *ones <= 9)
        return std::pair(value + static_cast<double>(*ones), std::size_t{2});
    return std::pair(value, std::size_t{1});
  }
  if (const auto small = index_in(kSmall, w)) return std::pair(static_cast<double>(*small), std::size_t{1});
  return std::nullopt;
}

std::string decimal_text(double value) {
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value);
  return ec == std::errc() ? std::string(buf.data(), end) : std::string("0");
}

// distance (metres) and angle (degrees) slots: the first number followed by a unit of each.
beckon::Slots slots_of_words(const Words& words) {
  static const Words kMetres = {"metres", "meters", "metre", "meter", "m"};
  static const Words kCentimetres = {"centimetres", "centimeters", "centimetre", "centimeter", "cm"};
  static const Words kDegrees = {"degrees", "degree", "deg"};
  const auto is_one_of = [](const Words& units, const std::string& w) {
    return std::find(units.begin(), units.end(), w) != units.end();
  };
  std::optional<double> distance;
  std::optional<double> angle;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const auto number = number_at(words, i);
    if (!number || i + number->second >= words.size()) continue;
    const std::string& unit = words[i + number->second];
    if (!distance && is_one_of(kMetres, unit)) distance = number->first;
    else if (!distance && is_one_of(kCentimetres, unit)) distance = number->first / 100.0;
    else if (!angle && is_one_of(kDegrees, unit)) angle = number->first;
  }
  beckon::Slots slots;
  if (distance) slots.emplace_back("distance", decimal_text(*distance));
  if (angle) slots.emplace_back("angle", decimal_text(*angle));
  return slots;
}

beckon::Json default_table() {
  const auto phrases = [](std::initializer_list<const char*> list) {
    beckon::Json a = beckon::Json::array();
    for (const char* p : list) a.push_back(beckon::Json(p));
    return a;
  };
  beckon::Json t = beckon::Json::object();
  t["forward"] = phrases({"go forward", "move forward", "drive forward", "forward", "ahead", "go straight",
                          "straight on"});
  t["backward"] = phrases({"go back", "go backward", "go backwards", "move back", "backward", "backwards",
                           "back up", "reverse"});
  t["left"] = phrases({"turn left", "rotate left", "go left", "left"});
  t["right"] = phrases({"turn right", "rotate right", "go right", "right"});
  t["stop"] = phrases({"stop", "halt", "freeze"});
  t["slower"] = phrases({"slower", "slow down", "less fast"});
  t["faster"] = phrases({"faster", "speed up", "quicker"});
  return t;
}

struct Action {
  std::string name;
  std::vector<Words> phrases;
};

// The table in config order; throws naming the action whose entry is malformed.
std::vector<Action> parse_table(const beckon::Json& table) {
  const auto bad = [](const std::string& action, const std::string& why) {
    return std::invalid_argument("parameter 'table': action '" + action + "' " + why +
                                 " (e.g. forward: [\"go forward\", \"ahead\"])");
  };
  if (!table.is_object() || table.size() == 0)
    throw std::invalid_argument("parameter 'table' must map at least one action to a list of phrases");
  std::vector<Action> actions;
  for (const auto& [name, value] : beckon::json::to_object(table)) {
    if (name.empty()) throw std::invalid_argument("parameter 'table': an action has an empty name");
    if (value.is_string()) throw bad(name, "must map to a list of phrases, not a single string");
    if (!value.is_array() || value.size() == 0) throw bad(name, "must map to a non-empty list of phrases");
    Action action{name, {}};
    for (const beckon::Json& phrase : beckon::json::to_array(value)) {
      if (!phrase.is_string()) throw bad(name, "has a phrase that is not a string");
      Words words = words_of(beckon::json::to_string(phrase));
      if (words.empty()) throw bad(name, "has a phrase without words ('" + beckon::json::to_string(phrase) + "')");
      action.phrases.push_back(std::move(words));
    }
    actions.push_back(std::move(action));
  }
  return actions;
}

}  // namespace

class IntentKeywords : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "intent.keywords",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description =
            "Maps utterance text to an intent with a word table from the config: the action with "
            "the "
            "longest phrase found word for word wins, 'stop' always wins; numbers with units "
            "become "
            "distance and angle slots.",
        .license = "Apache-2.0",
        .params = {Param::map("table", default_table(),
                              "action -> list of phrases, in priority order for ties"),
                   Param::real("min_confidence", 0.5,
                               "utterances less confident than this are not understood")
                       .range(0, 1)},
        .topics = {
            beckon::reads<beckon_msg_Utterance>("utterance", "beckon/utterance",
                                                beckon::Qos::command, "sentences to understand"),
            beckon::writes<beckon_msg_Intent>("intent", "beckon/intent", beckon::Qos::command,
                                              "one intent per understood utterance")}};
  }

  void on_configure() override {
    actions_ = parse_table(param<beckon::Json>("table"));
    min_confidence_ = param<double>("min_confidence");
    intent_ = publisher<beckon_msg_Intent>("intent");
    subscribe<beckon_msg_Utterance>("utterance", [this](const beckon_msg_Utterance& u) { understand(u); });
  }

 private:
  void understand(const beckon_msg_Utterance& utterance) {
    const std::string_view text = beckon::str(utterance.text);
    // Written so that NaN (possible on a remapped topic without the command QoS) fails it too.
    if (!(utterance.confidence >= min_confidence_)) {
      log_info("not understood: '", beckon::printable(text), "' (confidence ", utterance.confidence, " < ",
               min_confidence_, ")");
      return;
    }
    const Words words = words_of(text);
    const Action* action = best_action(words);
    if (!action) {
      log_info("not understood: '", beckon::printable(text), "'");
      return;
    }
    const beckon::Slots slots = slots_of_words(words);
    const auto intent = beckon::intent_for(utterance, action->name, slots, name(), now_ns());
    std::string slot_text;
    for (const auto& [key, value] : slots) slot_text += " " + key + "=" + value;
    log_info("intent ", action->name, slot_text, " <- '", beckon::printable(text), "'");
    if (!intent_.publish(*intent)) log_warn("could not publish an intent");
  }

  // Longest matching phrase (in words) wins, ties to the earlier action; "stop" beats everything
  // so a command that mentions stopping can never start a motion.
  const Action* best_action(const Words& words) const {
    const Action* best = nullptr;
    std::size_t best_length = 0;
    for (const Action& action : actions_) {
      std::size_t longest = 0;
      for (const Words& phrase : action.phrases)
        if (phrase.size() > longest && contains(words, phrase)) longest = phrase.size();
      if (longest > 0 && action.name == "stop") return &action;
      if (longest > best_length) {
        best = &action;
        best_length = longest;
      }
    }
    return best;
  }

  std::vector<Action> actions_;
  double min_confidence_ = 0.5;
  beckon::Publisher<beckon_msg_Intent> intent_;
};

BECKON_PLUGIN(IntentKeywords)
