// The confusion matrix of `beckon eval speech` and `beckon eval gestures` as a PNG. OpenCV stays behind this header.
#pragma once

#include <string>
#include <vector>

namespace beckon::plot {

// counts[r][c]: items whose expected label is rows[r] and whose result is cols[c]. Throws
// std::runtime_error when the file cannot be written.
void write_confusion_png(const std::string& file, const std::string& title, const std::vector<std::string>& rows,
                         const std::vector<std::string>& cols, const std::vector<std::vector<int>>& counts);

}  // namespace beckon::plot
