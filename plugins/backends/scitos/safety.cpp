#include "safety.hpp"

#include <algorithm>
#include <cmath>

namespace beckon::scitos {

Velocity MotorSafety::command(Velocity v) const {
  if (state_.stopped || !std::isfinite(v.linear) || !std::isfinite(v.angular)) return {};
  // One factor for both, so a clamped arc keeps its curvature.
  const double k = std::min({1.0, v.linear == 0 ? 1.0 : limits_.linear / std::abs(v.linear),
                             v.angular == 0 ? 1.0 : limits_.angular / std::abs(v.angular)});
  return {v.linear * k, v.angular * k};
}

bool MotorSafety::hazard(const std::string& name, bool active) {
  if (!active) {
    state_.hazards.erase(name);  // cleared, but the stop stays until a reset
    return false;
  }
  state_.hazards.insert(name);
  return engage(name);
}

bool MotorSafety::engage(const std::string& reason) {
  if (state_.stopped) return false;
  state_.stopped = true;
  state_.reason = reason;
  return true;
}

bool MotorSafety::reset(std::string* why) {
  if (!state_.hazards.empty()) {
    if (why) {
      *why = "cannot reset: ";
      bool first = true;
      for (const std::string& h : state_.hazards) *why += (first ? "" : ", ") + h, first = false;
      *why += state_.hazards.size() == 1 ? " is still active" : " are still active";
    }
    return false;
  }
  state_.stopped = false;
  state_.reason.clear();
  return true;
}

}  // namespace beckon::scitos
