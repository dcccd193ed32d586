// The pictures in a build without OpenCV (BECKON_WITH_OPENCV=OFF): they say so.
#include <stdexcept>

#include "beckon/plot/confusion.hpp"
#include "beckon/plot/path.hpp"

namespace beckon::plot {
namespace {
[[noreturn]] void unavailable(const std::string& file) {
  throw std::runtime_error(file + ": cannot draw pictures: beckon was built without OpenCV (BECKON_WITH_OPENCV=OFF)");
}
}  // namespace

void write_confusion_png(const std::string& file, const std::string&, const std::vector<std::string>&,
                         const std::vector<std::string>&, const std::vector<std::vector<int>>&) {
  unavailable(file);
}

void write_path_png(const std::string& file, const std::string&, const std::vector<PathPose>&,
                    const std::vector<PathMarker>&, const PathMap*, const std::vector<PathObject>&) {
  unavailable(file);
}

}  // namespace beckon::plot
