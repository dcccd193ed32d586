// Number words -> value. Accepts exactly the language of grammars/numbers.gram, so a `#` tag on
// <number> always gets a value:
//   integer  := zero | oh | digit digit+ | cardinal | (one | a) million
//   cardinal := [(below_thousand | a) thousand [and]] below_thousand | (below_thousand | a) thousand
//   below_thousand := (nonzero | a) hundred [[and] below_hundred] | below_hundred
//   below_hundred  := nonzero | ten..nineteen | twenty..ninety [nonzero]
//   number   := integer [point digit+]
#include <algorithm>
#include <array>
#include <sstream>

#include "internal.hpp"

namespace beckon::grammar {
namespace {

constexpr std::array<std::string_view, 10> kDigits = {"zero", "one", "two", "three", "four",
                                                      "five", "six", "seven", "eight", "nine"};
constexpr std::array<std::string_view, 10> kTeens = {"ten", "eleven", "twelve", "thirteen", "fourteen",
                                                     "fifteen", "sixteen", "seventeen", "eighteen", "nineteen"};
constexpr std::array<std::string_view, 8> kTens = {"twenty", "thirty", "forty", "fifty",
                                                   "sixty", "seventy", "eighty", "ninety"};

template <std::size_t N>
int index_of(const std::array<std::string_view, N>& names, std::string_view word) {
  for (std::size_t i = 0; i < N; ++i)
    if (names[i] == word) return static_cast<int>(i);
  return -1;
}

// 0..9 for a digit word ("oh" is zero), -1 otherwise.
int digit_value(std::string_view word) { return word == "oh" ? 0 : index_of(kDigits, word); }

class CardinalReader {
 public:
  explicit CardinalReader(const std::vector<std::string>& words) : words_(words) {}

  // The whole sequence as a cardinal, or nullopt.
  std::optional<long> read_all() {
    const std::optional<long> value = cardinal();
    if (!value || pos_ != words_.size()) return std::nullopt;
    return value;
  }

 private:
  bool at(std::string_view word, std::size_t offset = 0) const {
    return pos_ + offset < words_.size() && words_[pos_ + offset] == word;
  }
  int nonzero_at(std::size_t offset = 0) const {
    if (pos_ + offset >= words_.size()) return -1;
    const int d = index_of(kDigits, words_[pos_ + offset]);
    return d > 0 ? d : -1;
  }

  std::optional<long> below_hundred() {
    if (pos_ >= words_.size()) return std::nullopt;
    if (const int teen = index_of(kTeens, words_[pos_]); teen >= 0) {
      ++pos_;
      return 10 + teen;
    }
    if (const int tens = index_of(kTens, words_[pos_]); tens >= 0) {
      ++pos_;
      long value = 20 + 10L * tens;
      if (const int unit = nonzero_at(); unit > 0) {
        ++pos_;
        value += unit;
      }
      return value;
    }
    if (const int unit = nonzero_at(); unit > 0) {
      ++pos_;
      return unit;
    }
    return std::nullopt;
  }

  std::optional<long> below_thousand() {
    const int multiplier = at("a") ? 1 : nonzero_at();
    if (multiplier > 0 && at("hundred", 1)) {
      pos_ += 2;
      long value = 100L * multiplier;
      const std::size_t before_and = pos_;
      const bool has_and = at("and");
      if (has_and) ++pos_;
      if (const std::optional<long> rest = below_hundred()) value += *rest;
      else if (has_and) pos_ = before_and;  // "hundred and" must go on; leave it for the caller to reject
      return value;
    }
    return below_hundred();
  }

  std::optional<long> cardinal() {
    if ((at("one") || at("a")) && at("million", 1)) {
      pos_ += 2;
      return 1'000'000;
    }
    std::optional<long> thousands;
    if (at("a") && at("thousand", 1)) {
      ++pos_;
      thousands = 1;
    } else {
      thousands = below_thousand();
      if (!thousands) return std::nullopt;
    }
    if (!at("thousand")) return thousands;
    ++pos_;
    long value = *thousands * 1000;
    const std::size_t before_and = pos_;
    const bool has_and = at("and");
    if (has_and) ++pos_;
    if (const std::optional<long> rest = below_thousand()) value += *rest;
    else if (has_and) pos_ = before_and;
    return value;
  }

  const std::vector<std::string>& words_;
  std::size_t pos_ = 0;
};

// The integer part as decimal digits ("112" for "one one two"), or nullopt.
std::optional<std::string> integer_digits(const std::vector<std::string>& words) {
  if (words.empty()) return std::nullopt;
  if (words.size() == 1 && digit_value(words[0]) == 0) return "0";
  if (words.size() >= 2 && std::all_of(words.begin(), words.end(), [](const std::string& w) { return digit_value(w) >= 0; })) {
    std::string digits;
    for (const std::string& w : words) digits += static_cast<char>('0' + digit_value(w));
    return digits;
  }
  if (const std::optional<long> value = CardinalReader(words).read_all()) return std::to_string(*value);
  return std::nullopt;
}

}  // namespace

std::optional<double> words_to_number(const std::vector<std::string>& words) {
  const auto point = std::find(words.begin(), words.end(), "point");
  const std::optional<std::string> integer = integer_digits(std::vector<std::string>(words.begin(), point));
  if (!integer) return std::nullopt;
  std::string text = *integer;
  if (point != words.end()) {
    if (point + 1 == words.end()) return std::nullopt;  // "two point"
    text += '.';
    for (auto w = point + 1; w != words.end(); ++w) {
      const int d = digit_value(*w);
      if (d < 0) return std::nullopt;  // also rejects a second "point"
      text += static_cast<char>('0' + d);
    }
  }
  return std::stod(text);
}

std::optional<double> words_to_number(std::string_view words) { return words_to_number(normalize_words(words)); }

}  // namespace beckon::grammar
