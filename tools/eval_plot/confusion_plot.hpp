// The confusion matrix of `beckon eval speech` as a PNG. OpenCV stays behind this header.
#pragma once

#include <string>
#include <vector>

namespace beckon::speech {

// counts[r][c]: items whose expected label is rows[r] and whose result is cols[c]. Throws
// std::runtime_error when the file cannot be written.
void write_confusion_png(const std::string& file, const std::string& title, const std::vector<std::string>& rows,
                         const std::vector<std::string>& cols, const std::vector<std::vector<int>>& counts);

}  // namespace beckon::speech
