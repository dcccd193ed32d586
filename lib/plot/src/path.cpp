#include "beckon/plot/path.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "beckon/text/format.hpp"

namespace beckon::plot {
namespace {

constexpr int font = cv::FONT_HERSHEY_SIMPLEX;
// A square plot, so that both axes get the same number of grid lines, with the legend to its right.
constexpr int width = 900, height = 700, plot_left = 76, plot_top = 44, side = 570;
constexpr int legend_left = plot_left + side + 20, legend_right = width - 8,
              legend_bottom = height - 10;
constexpr int pad = 60;  // keeps the fixed-length heading arrows well inside the plot
constexpr int disc_radius = 10;

// Beyond 1000 km a finite reading is corrupt too, and it would overflow the pixel maths.
bool usable(const PathPose& p) {
  constexpr double limit = 1e6;
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.yaw) &&
         std::abs(p.x) < limit && std::abs(p.y) < limit;
}

// Hershey fonts draw only ASCII; any other byte would come out as a '?' of its own.
std::string ascii(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += text[i];
    } else if (c < 0x20) {
      out += ' ';
    } else if (c == 0xc2 && i + 1 < text.size() &&
               static_cast<unsigned char>(text[i + 1]) == 0xb0) {
      out += " deg";  // "turn 90°" is a likely label
      ++i;
    } else if (c >= 0xc0) {
      out += '?';  // one per character: the continuation bytes 0x80..0xbf add none
    }
  }
  return out;
}

// "0.25", "0.5", "1", "-2": no more decimals than the grid step needs.
std::string metres(double v) { return text::decimal(v, 2); }

int lines_in(double lo, double hi, double step) {
  return static_cast<int>(std::floor(hi / step) - std::ceil(lo / step)) + 1;
}

// The finest of 0.25, 0.5, 1, 2, 5, 10, 20, 50, ... m that gives at most 10 grid lines on each
// axis. The view is square and the step before gave 11 or more, so this one gives at least 4.
double grid_step(double x_lo, double x_hi, double y_lo, double y_hi) {
  std::vector<double> steps = {0.25, 0.5};
  for (double decade = 1; decade < 1e8; decade *= 10)
    for (const double mantissa : {1.0, 2.0, 5.0}) steps.push_back(mantissa * decade);
  for (const double step : steps)
    if (lines_in(x_lo, x_hi, step) <= 10 && lines_in(y_lo, y_hi, step) <= 10) return step;
  return steps.back();
}

int text_width(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, font, scale, 1, &baseline).width;
}

// Word-wraps text to `limit` pixels; a word wider than a whole line is cut.
std::vector<std::string> wrap(const std::string& text, double scale, int limit) {
  std::vector<std::string> lines;
  std::string line, word;
  std::istringstream words(text);
  while (words >> word) {
    const std::string joined = line.empty() ? word : line + ' ' + word;
    if (text_width(joined, scale) <= limit) {
      line = joined;
      continue;
    }
    if (!line.empty()) lines.push_back(line);
    while (word.size() > 1 && text_width(word, scale) > limit) {
      std::size_t n = word.size() - 1;
      while (n > 1 && text_width(word.substr(0, n), scale) > limit) --n;
      lines.push_back(word.substr(0, n));
      word.erase(0, n);
    }
    line = word;
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

void heading_arrow(cv::Mat& image, cv::Point from, double yaw, const cv::Scalar& colour,
                   int thickness, int length) {
  // Image rows grow downwards, so a counter-clockwise yaw turns the arrow up.
  const cv::Point to(from.x + cvRound(length * std::cos(yaw)),
                     from.y - cvRound(length * std::sin(yaw)));
  cv::circle(image, from, thickness + 2, colour, cv::FILLED, cv::LINE_AA);
  cv::arrowedLine(image, from, to, colour, thickness, cv::LINE_AA, 0, 0.3);
}

}  // namespace

void write_path_png(const std::string& file, const std::string& title,
                    const std::vector<PathPose>& path, const std::vector<PathMarker>& markers,
                    const PathMap* map, const std::vector<PathObject>& objects) {
  if (path.empty())
    throw std::runtime_error("cannot write the plot " + file + ": the path is empty");
  std::vector<PathPose> poses;
  std::copy_if(path.begin(), path.end(), std::back_inserter(poses), usable);
  if (poses.empty())
    throw std::runtime_error("cannot write the plot " + file + ": the path has no finite pose");

  // Equal scale: the bounding box of the path and the markers, at least 2 m each way so that a
  // robot that only turned still gets a readable view, centred in the square plot.
  double x0 = poses[0].x, x1 = x0, y0 = poses[0].y, y1 = y0;
  const auto extend = [&](const PathPose& p) {
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  };
  for (const PathPose& p : poses) extend(p);
  for (const PathMarker& m : markers)
    if (usable(m.pose)) extend(m.pose);
  if (map && map->width > 0 && map->height > 0) {
    extend({map->origin_x, map->origin_y, 0});
    extend({map->origin_x + map->width * map->resolution, map->origin_y + map->height * map->resolution, 0});
  }
  for (const PathObject& o : objects)
    if (std::isfinite(o.x) && std::isfinite(o.y)) {
      extend({o.x - o.half_x - 0.3, o.y - o.half_y - 0.3, 0});
      extend({o.x + o.half_x + 0.3, o.y + o.half_y + 0.3, 0});
    }
  const double span = std::max({x1 - x0, y1 - y0, 2.0});
  const double scale = (side - 2 * pad) / span;  // pixels per metre
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2, half = side / 2.0 / scale;
  const auto to_px = [&](double x, double y) {
    return cv::Point(cvRound(side / 2.0 + (x - cx) * scale),
                     cvRound(side / 2.0 - (y - cy) * scale));
  };

  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  // Drawing into this view clips to the plot.
  cv::Mat plot = image(cv::Rect(plot_left, plot_top, side, side));
  const cv::Scalar black(0, 0, 0), grey(120, 120, 120), path_colour(200, 120, 30);
  const cv::Scalar start_colour(50, 160, 40), end_colour(40, 40, 220);
  const cv::Scalar disc_colour(0, 150, 255), disc_edge(0, 90, 170);
  const std::string heading = ascii(title);
  double title_scale = 0.55;
  while (title_scale > 0.35 && text_width(heading, title_scale) > width - 20) title_scale -= 0.05;
  cv::putText(image, heading, {10, 26}, font, title_scale, black, 1, cv::LINE_AA);

  // The map under everything else: one rectangle per cell that is not free.
  if (map && map->cells.size() == std::size_t(map->width) * std::size_t(map->height)) {
    for (int r = 0; r < map->height; ++r)
      for (int c = 0; c < map->width; ++c) {
        const std::uint8_t cell = map->cells[std::size_t(r) * std::size_t(map->width) + std::size_t(c)];
        if (cell == 0) continue;
        const double x = map->origin_x + c * map->resolution, y = map->origin_y + r * map->resolution;
        cv::rectangle(plot, cv::Rect(to_px(x, y + map->resolution), to_px(x + map->resolution, y)),
                      cell == 1 ? cv::Scalar(90, 90, 90) : cv::Scalar(235, 235, 235), cv::FILLED);
      }
  }

  // Metre grid with ticks in metres; the lines through the origin of odometry a little darker.
  const double step = grid_step(cx - half, cx + half, cy - half, cy + half);
  for (double k = std::ceil((cx - half) / step); k * step <= cx + half; ++k) {
    const int px = to_px(k * step, cy).x;
    cv::line(plot, {px, 0}, {px, side},
             k == 0 ? cv::Scalar(160, 160, 160) : cv::Scalar(225, 225, 225), 1);
    const std::string tick = metres(k * step);
    cv::putText(image, tick, {plot_left + px - text_width(tick, 0.4) / 2, plot_top + side + 18},
                font, 0.4, black, 1, cv::LINE_AA);
  }
  for (double k = std::ceil((cy - half) / step); k * step <= cy + half; ++k) {
    const int py = to_px(cx, k * step).y;
    cv::line(plot, {0, py}, {side, py},
             k == 0 ? cv::Scalar(160, 160, 160) : cv::Scalar(225, 225, 225), 1);
    const std::string tick = metres(k * step);
    cv::putText(image, tick, {plot_left - 6 - text_width(tick, 0.4), plot_top + py + 5}, font, 0.4,
                black, 1, cv::LINE_AA);
  }
  cv::rectangle(image, cv::Rect(plot_left, plot_top, side, side), grey, 1);
  cv::putText(image, "x [m]",
              {plot_left + side / 2 - text_width("x [m]", 0.45) / 2, plot_top + side + 42}, font,
              0.45, black, 1, cv::LINE_AA);
  {
    // Written upwards, like a printed y axis.
    cv::Mat label(20, 60, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, "y [m]", {(60 - text_width("y [m]", 0.45)) / 2, 15}, font, 0.45, black, 1,
                cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
    rotated.copyTo(image(cv::Rect(4, plot_top + side / 2 - 30, 20, 60)));
  }

  // The world's objects: footprints with their names, under the path.
  for (const PathObject& o : objects) {
    if (!std::isfinite(o.x) || !std::isfinite(o.y)) continue;
    const double hx = std::max(o.half_x, 0.05), hy = std::max(o.half_y, 0.05);
    const cv::Scalar object_colour(60, 60, 160);
    cv::rectangle(plot, cv::Rect(to_px(o.x - hx, o.y + hy), to_px(o.x + hx, o.y - hy)), object_colour, 2,
                  cv::LINE_AA);
    const std::string name = ascii(o.label);
    const cv::Point below = to_px(o.x, o.y - hy);
    cv::putText(plot, name, {below.x - text_width(name, 0.4) / 2, below.y + 16}, font, 0.4, object_colour, 1,
                cv::LINE_AA);
  }

  // `ink` remembers what is drawn so that marker discs can keep clear of it.
  cv::Mat ink(side, side, CV_8U, cv::Scalar(0)), discs(side, side, CV_8U, cv::Scalar(0));
  std::vector<cv::Point> line;
  for (const PathPose& p : poses) line.push_back(to_px(p.x, p.y));
  cv::polylines(plot, line, false, path_colour, 2, cv::LINE_AA);
  cv::polylines(ink, line, false, 255, 4);
  // The start is short and thick on top of the long, thin end, so both show when they coincide
  // (a robot that turned full circle or not at all).
  const cv::Point start = line.front(), end = line.back();
  for (cv::Mat* target : {&plot, &ink}) {
    const bool mask = target == &ink;
    heading_arrow(*target, end, poses.back().yaw, mask ? cv::Scalar(255) : end_colour, 2, 46);
    heading_arrow(*target, start, poses.front().yaw, mask ? cv::Scalar(255) : start_colour, 4, 34);
  }

  // A disc that would cover an earlier one moves to the nearby spot with the least under it, tied
  // to its place by a thin line; several commands are often executed at one spot (turn, then go).
  const auto under = [](const cv::Mat& mask, cv::Point c) {
    const cv::Rect box =
        cv::Rect(c.x - disc_radius, c.y - disc_radius, 2 * disc_radius + 1, 2 * disc_radius + 1) &
        cv::Rect(0, 0, side, side);
    return cv::countNonZero(mask(box));
  };
  struct Placed {
    std::size_t index;
    cv::Point at, disc;
  };
  std::vector<Placed> placed;
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const PathPose& p = markers[i].pose;
    if (!usable(p)) continue;
    const cv::Point at = to_px(p.x, p.y);
    cv::Point disc = at;
    if (under(discs, at) > 0) {
      int best = INT_MAX;
      for (int ring = 1; ring <= 3; ++ring) {
        for (int k = 0; k < 12; ++k) {
          const double angle = CV_PI / 4 + 2 * CV_PI * k / 12;  // up and right first
          const int distance = ring * (2 * disc_radius + 6);
          const cv::Point c(at.x + cvRound(distance * std::cos(angle)),
                            at.y - cvRound(distance * std::sin(angle)));
          if (c.x < disc_radius || c.y < disc_radius || c.x >= side - disc_radius ||
              c.y >= side - disc_radius)
            continue;
          const int cost = 1000 * under(discs, c) + under(ink, c) + 100 * ring;
          if (cost < best) best = cost, disc = c;
        }
      }
      cv::line(ink, at, disc, 255, 2);
    }
    cv::circle(discs, disc, disc_radius, 255, cv::FILLED);
    placed.push_back({i, at, disc});
  }
  // Tie lines first, so that discs sitting on the same spot hide their ends.
  for (const Placed& m : placed) {
    if (m.disc == m.at) continue;
    cv::line(plot, m.at, m.disc, disc_edge, 1, cv::LINE_AA);
    cv::circle(plot, m.at, 3, disc_edge, cv::FILLED, cv::LINE_AA);
  }
  for (const Placed& m : placed) {
    cv::circle(plot, m.disc, disc_radius, disc_colour, cv::FILLED, cv::LINE_AA);
    cv::circle(plot, m.disc, disc_radius, disc_edge, 1, cv::LINE_AA);
    const std::string number = std::to_string(m.index + 1);
    const double number_scale = number.size() > 2 ? 0.3 : number.size() > 1 ? 0.38 : 0.42;
    cv::putText(plot, number, {m.disc.x - text_width(number, number_scale) / 2, m.disc.y + 5}, font,
                number_scale, black, 1, cv::LINE_AA);
  }

  // Legend: what the arrows mean, then "N label" per marker at the largest text size that fits
  // with labels wrapped; failing that each label is cut to one line, and what still does not fit
  // is counted in a last line.
  int y = plot_top + 10;
  heading_arrow(image, {legend_left + 4, y}, 0, start_colour, 4, 30);
  cv::putText(image, "start", {legend_left + 44, y + 5}, font, 0.45, black, 1, cv::LINE_AA);
  y += 24;
  heading_arrow(image, {legend_left + 4, y}, 0, end_colour, 2, 30);
  cv::putText(image, "end", {legend_left + 44, y + 5}, font, 0.45, black, 1, cv::LINE_AA);
  y += 26;
  std::vector<std::string> labels;
  for (const PathMarker& m : markers)
    labels.push_back(ascii(m.label) + (usable(m.pose) ? "" : " (no pose)"));
  const std::string widest_number = std::to_string(markers.size());
  double text_scale = 0.45;
  bool one_line = false;
  int line_height = 0, ascent = 0, number_width = 0, label_width = 0;
  const auto entry = [&](const std::string& label) {
    std::vector<std::string> lines = wrap(label, text_scale, label_width);
    if (one_line && lines.size() > 1) {
      while (!lines[0].empty() && text_width(lines[0] + "..", text_scale) > label_width)
        lines[0].pop_back();
      lines = {lines[0] + ".."};
    }
    return lines;
  };
  for (const auto& [size, cut] :
       {std::pair{45, false}, {42, false}, {39, false}, {36, false}, {33, false}, {33, true}}) {
    text_scale = size / 100.0, one_line = cut;
    int baseline = 0;
    ascent = cv::getTextSize("Ag", font, text_scale, 1, &baseline).height;
    line_height = ascent + baseline + 3;
    number_width = text_width(widest_number, text_scale) + 8;
    label_width = legend_right - legend_left - number_width;
    int needed = 0;
    for (const std::string& label : labels)
      needed += static_cast<int>(entry(label).size()) * line_height + 2;
    if (y + needed <= legend_bottom) break;
  }
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const std::vector<std::string> lines = entry(labels[i]);
    const int room = static_cast<int>(lines.size() + (i + 1 < labels.size() ? 1 : 0)) * line_height;
    if (y + room > legend_bottom) {
      cv::putText(image, "... " + std::to_string(labels.size() - i) + " more",
                  {legend_left, y + ascent}, font, text_scale, grey, 1, cv::LINE_AA);
      break;
    }
    const std::string number = std::to_string(i + 1);
    cv::putText(image, number,
                {legend_left + number_width - 8 - text_width(number, text_scale), y + ascent}, font,
                text_scale, disc_edge, 1, cv::LINE_AA);
    for (const std::string& text : lines) {
      cv::putText(image, text, {legend_left + number_width, y + ascent}, font, text_scale, black, 1,
                  cv::LINE_AA);
      y += line_height;
    }
    y += 2;
  }

  bool written = false;
  try {
    written = cv::imwrite(file, image);
  } catch (const cv::Exception&) {
    // imwrite throws instead of returning false when the name has no image extension it knows.
  }
  if (!written) throw std::runtime_error("cannot write the plot " + file);
}

}  // namespace beckon::plot
