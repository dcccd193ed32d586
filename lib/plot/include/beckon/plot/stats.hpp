// Figures the evaluators (beckon eval speech, beckon eval gestures) print the same way.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace beckon::plot {

// The p-quantile (0..1) of v, interpolated linearly between the two nearest ranks; 0 when empty.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

}  // namespace beckon::plot
