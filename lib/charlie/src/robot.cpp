#include "beckon/charlie/robot.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "beckon/files/files.hpp"

namespace beckon::charlie {

Robot::Robot(RobotSpec spec, geometry::Pose2D start) : spec_(spec), pose_(start) {}

std::optional<std::string> Robot::apply(const Command& command) {
  check(command);
  const auto fraction = [&](std::uint8_t byte) { return spec_.top_wheel_speed_m_s * byte / 255.0; };
  switch (command.code) {
    case Code::stop:
      stop();
      break;
    case Code::forward:
      left_ = right_ = fraction(command.params[0]);
      break;
    case Code::motors:
      left_ = fraction(command.params[0]);
      right_ = fraction(command.params[1]);
      break;
    case Code::turn_left:
      left_ = -spec_.turn_wheel_speed_m_s;
      right_ = spec_.turn_wheel_speed_m_s;
      break;
    case Code::turn_right:
      left_ = spec_.turn_wheel_speed_m_s;
      right_ = -spec_.turn_wheel_speed_m_s;
      break;
    case Code::tilt:
      tilt_ = command.params[0];
      break;
    case Code::read_line:
      return line_sensors;
    case Code::read_distance: {
      const std::optional<double> d = distance_ahead();
      return d ? std::to_string(static_cast<int>(std::lround(*d * 100))) : std::string("-1");
    }
  }
  return std::nullopt;
}

void Robot::stop() { left_ = right_ = 0; }

void Robot::step(double dt) {
  const double v = linear_m_s(), w = angular_rad_s();
  if (std::abs(w) < 1e-9) {
    pose_.x += v * dt * std::cos(pose_.yaw);
    pose_.y += v * dt * std::sin(pose_.yaw);
  } else {  // on the exact arc
    const double yaw = pose_.yaw + w * dt;
    pose_.x += v / w * (std::sin(yaw) - std::sin(pose_.yaw));
    pose_.y -= v / w * (std::cos(yaw) - std::cos(pose_.yaw));
    pose_.yaw = std::remainder(yaw, 2 * std::numbers::pi);
  }
}

std::optional<double> Robot::distance_ahead() const {
  const double dx = std::cos(pose_.yaw), dy = std::sin(pose_.yaw);
  double nearest = std::numeric_limits<double>::infinity();
  for (const Wall& w : walls) {
    // Ray (pose + t d) against segment (p0 + s (p1 - p0)), t >= 0, s in [0, 1].
    const double ex = w.x1 - w.x0, ey = w.y1 - w.y0;
    const double denom = dx * ey - dy * ex;
    if (std::abs(denom) < 1e-12) continue;
    const double qx = w.x0 - pose_.x, qy = w.y0 - pose_.y;
    const double t = (qx * ey - qy * ex) / denom;
    const double s = (qx * dy - qy * dx) / denom;
    if (t >= 0 && s >= 0 && s <= 1) nearest = std::min(nearest, t);
  }
  if (nearest > spec_.distance_range_m) return std::nullopt;
  return nearest;
}

ScriptStore::ScriptStore(std::filesystem::path folder) : folder_(std::move(folder)) {
  std::filesystem::create_directories(folder_);
}

std::filesystem::path ScriptStore::file(std::uint8_t slot) const {
  char name[16];
  std::snprintf(name, sizeof name, "slot-%03d.py", slot);
  return folder_ / name;
}

void ScriptStore::save(const SaveScript& script) const {
  encode(script);  // checks its size
  files::write_atomically(file(script.slot), script.code);
}

std::optional<std::string> ScriptStore::load(std::uint8_t slot) const {
  std::ifstream in(file(slot), std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<Command> script_commands(const std::string& code) {
  std::vector<Command> out;
  std::istringstream lines(code);
  int number = 0;
  for (std::string line; std::getline(lines, line);) {
    ++number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string body = line.substr(first, line.find_last_not_of(" \t\r") + 1 - first);
    const std::string call = "executeCommand(";
    if (body.rfind(call, 0) != 0 || body.back() != ')')
      throw ProtocolError("script line " + std::to_string(number) +
                          ": the simulator runs only executeCommand(...) lines: " + body);
    std::vector<int> values;
    std::istringstream args(body.substr(call.size(), body.size() - call.size() - 1));
    for (std::string arg; std::getline(args, arg, ',');) {
      arg.erase(0, arg.find_first_not_of(" \t"));
      arg.erase(arg.find_last_not_of(" \t") + 1);
      try {
        std::size_t used = 0;
        values.push_back(std::stoi(arg, &used));
        if (arg.find_first_not_of(" \t", used) != std::string::npos)
          throw std::invalid_argument(arg);
      } catch (const std::exception&) {
        throw ProtocolError("script line " + std::to_string(number) + ": '" + arg +
                            "' is not a byte");
      }
    }
    if (values.empty() || values[0] < 0 || values[0] > 255 ||
        !name(static_cast<std::uint8_t>(values[0])))
      throw ProtocolError("script line " + std::to_string(number) + ": unknown command in " + body);
    Command c{static_cast<Code>(values[0]), {}};
    for (std::size_t i = 1; i < values.size(); ++i) {
      if (values[i] < 0 || values[i] > 255)
        throw ProtocolError("script line " + std::to_string(number) + ": " +
                            std::to_string(values[i]) + " is not a byte");
      c.params.push_back(static_cast<std::uint8_t>(values[i]));
    }
    try {
      check(c);
    } catch (const ProtocolError& e) {
      throw ProtocolError("script line " + std::to_string(number) + ": " + e.what());
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace beckon::charlie
