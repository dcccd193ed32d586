// Charlie as backend.charlie_sim simulates it (seed 004, section 2.1, Tables 1, 2 and 7): two DC
// motors driven at byte/255 of their top speed, edge rotation on the spot, the S3003 camera
// servo within 0 .. 135 degrees, the SR04 distance sensor, and 256 script slots kept in files.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "beckon/charlie/protocol.hpp"
#include "beckon/geometry/pose.hpp"

namespace beckon::charlie {

struct RobotSpec {
  double wheel_base_m = 0.14;          // between the GoShield-GR's wheels
  double top_wheel_speed_m_s = 0.40;   // a motor at 255 (75:1 micro metal gearmotors)
  double turn_wheel_speed_m_s = 0.15;  // each wheel, opposite ways, in an edge rotation
  double distance_range_m = 4.0;       // the SR04's range; beyond it reads as out of range
};

// A wall or obstacle the distance sensor can see: a segment on the floor.
struct Wall {
  double x0, y0, x1, y1;
};

class Robot {
 public:
  explicit Robot(RobotSpec spec = {}, geometry::Pose2D start = {});

  // Applies one checked command; a read command returns what the robot answers (section 3.1:
  // read_line is 12 characters of '0'/'1'; read_distance is the distance in cm, or "-1" out of
  // range).
  std::optional<std::string> apply(const Command& command);
  // Moves the robot on for dt seconds with its wheels as they are.
  void step(double dt);
  // Both motors off (the OFF command, and what the server does when its client goes away).
  void stop();

  const geometry::Pose2D& pose() const { return pose_; }
  double left_wheel_m_s() const { return left_; }
  double right_wheel_m_s() const { return right_; }
  double linear_m_s() const { return (left_ + right_) / 2; }
  double angular_rad_s() const { return (right_ - left_) / spec_.wheel_base_m; }
  int tilt_degrees() const { return tilt_; }
  bool moving() const { return left_ != 0 || right_ != 0; }

  std::vector<Wall> walls;                    // what the distance sensor sees
  std::string line_sensors = "000000000000";  // what read_line answers (a line under sensor k: '1')

  // Distance (m) from the front of the robot to the nearest wall straight ahead, if in range.
  std::optional<double> distance_ahead() const;

 private:
  RobotSpec spec_;
  geometry::Pose2D pose_;
  double left_ = 0, right_ = 0;
  int tilt_ = 45;
};

// The robot's 256 script slots, one file each (slot-NNN.py) in a folder; a save replaces a slot
// atomically (a crash leaves the old script or the new one).
class ScriptStore {
 public:
  explicit ScriptStore(std::filesystem::path folder);
  void save(const SaveScript& script) const;
  std::optional<std::string> load(std::uint8_t slot) const;
  std::filesystem::path file(std::uint8_t slot) const;

 private:
  std::filesystem::path folder_;
};

// The commands a script sends: each line `executeCommand(a, b, ...)` (the seed's scripting
// call) in order; other lines (comments, blank) are skipped, anything else is a ProtocolError
// naming the line, because the simulator runs only this part of the scripting language.
std::vector<Command> script_commands(const std::string& code);

}  // namespace beckon::charlie
