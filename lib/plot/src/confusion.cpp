#include "beckon/plot/confusion.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace beckon::plot {

void write_confusion_png(const std::string& file, const std::string& title, const std::vector<std::string>& rows,
                         const std::vector<std::string>& cols, const std::vector<std::vector<int>>& counts) {
  constexpr int cell = 34, left = 120, top = 130, margin = 20;
  const int width = std::max(left + cell * static_cast<int>(cols.size()) + margin, 640);
  const int height = top + cell * static_cast<int>(rows.size()) + margin;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  cv::putText(image, title, {10, 24}, font, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  std::vector<int> row_totals(rows.size(), 0);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (const int n : counts[r]) row_totals[r] += n;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    // Column labels written upwards so long words fit.
    cv::Mat label(cell, top - 40, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, cols[c].substr(0, 14), {2, cell / 2 + 5}, font, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    rotated.copyTo(image(cv::Rect(left + static_cast<int>(c) * cell, 36, cell, top - 40)));
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const int y = top + static_cast<int>(r) * cell;
    cv::putText(image, rows[r].substr(0, 14), {6, y + cell / 2 + 5}, font, 0.42, {0, 0, 0}, 1, cv::LINE_AA);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      const int x = left + static_cast<int>(c) * cell;
      const int n = counts[r][c];
      // Shade by the share of the row: dark blue = all of that row's items landed here.
      const double share = row_totals[r] ? static_cast<double>(n) / row_totals[r] : 0;
      const cv::Scalar colour(255, 255 - 200 * share, 255 - 230 * share);
      cv::rectangle(image, cv::Rect(x, y, cell, cell), colour, cv::FILLED);
      cv::rectangle(image, cv::Rect(x, y, cell, cell), {200, 200, 200}, 1);
      if (n > 0)
        cv::putText(image, std::to_string(n), {x + 8, y + cell / 2 + 5}, font, 0.45,
                    share > 0.5 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
  }
  if (!cv::imwrite(file, image)) throw std::runtime_error("cannot write the plot " + file);
}

}  // namespace beckon::plot
