// Numbers and names in messages people read.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace beckon::text {

// Fixed decimals, and never "-0.000": fixed(-0.0004, 3) is "0.000".
std::string fixed(double value, int decimals);
// At most `decimals` decimals, without trailing zeros: decimal(2.50, 3) is "2.5", decimal(3, 3)
// is "3", decimal(-0.0004, 3) is "0".
std::string decimal(double value, int decimals);

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
// The candidates closest to name, best first, at most count, none further than
// max(3, |name| / 2) edits.
std::vector<std::string> nearest(const std::string& name, const std::vector<std::string>& candidates,
                                 std::size_t count = 3);

// The non-empty items of a list written with a separator: split("a,,b", ',') is {"a", "b"}.
std::vector<std::string> split(std::string_view text, char separator);

}  // namespace beckon::text
