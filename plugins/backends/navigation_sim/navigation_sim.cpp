// backend.navigation_sim: a robot and its navigation stack, simulated on an occupancy map, where no
// Scitos (or nav2) is at hand. It takes what a ROS 2 robot with nav2 takes — a
// geometry_msgs/PoseStamped goal on rt/goal_pose and geometry_msgs/Twist on rt/cmd_vel — plans an
// A* path kept a radius from the walls, drives it within velocity and acceleration limits on
// unicycle kinematics, and answers like the robot: nav_msgs/Odometry on rt/odom (frame map: the
// simulation knows where it is) and its bumper (std_msgs/Bool) on rt/bumper when it runs into a
// wall. Only the host clock is read, so the replay clock reproduces a run exactly.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "beckon/geometry/ros.hpp"
#include "beckon/nav/motion.hpp"
#include "beckon/plugin.hpp"
#include "beckon/text/format.hpp"
#include "beckon/nav/occupancy.hpp"

namespace {

constexpr double kHeadingGain = 2.5;  // rad/s of turn per rad of heading error while driving a path
constexpr double kTurnInPlace = 0.6;  // rad: a corner sharper than this is turned on the spot
constexpr double kCornerReach = 0.15;  // m: an intermediate waypoint this close is passed

using beckon::geometry::Pose2D;
using beckon::geometry::wrap_radians;
using beckon::nav::stopping_speed;
using beckon::text::fixed;

}  // namespace

class NavigationSim : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    using beckon::Qos;
    return {
        .name = "backend.navigation_sim",
        .kind = beckon::Kind::backend,
        .version = "1.0.0",
        .description =
            "Simulated robot with a navigation stack on a map_server occupancy map: nav2 goals "
            "(PoseStamped on "
            "rt/goal_pose) are planned with A* a radius from the walls and driven within velocity "
            "and "
            "acceleration "
            "limits; Twist on rt/cmd_vel drives it directly (with a watchdog); publishes "
            "nav_msgs/Odometry in the "
            "map frame and its bumper.",
        .license = "Apache-2.0",
        .params =
            {Param::path("map", "",
                         "map_server YAML of the occupancy map; empty = an open 20 m x 20 m floor "
                         "around the start"),
             Param::list("start", beckon::json::parse("[0, 0, 0]"),
                         "start pose [x m, y m, yaw deg] in the map frame"),
             Param::real("radius", 0.35,
                         "robot radius kept from walls by paths, and its bumper's reach")
                 .range(0.01, 2)
                 .unit("m"),
             Param::real(
                 "path_margin", 0.15,
                 "paths keep radius + this from walls (an inflation layer: the robot cuts corners)")
                 .range(0, 2)
                 .unit("m"),
             Param::real("speed", 0.6, "cruise speed along a path").range(0.01, 5).unit("m/s"),
             Param::real("turn_speed", 1.2, "cruise turn rate along a path")
                 .range(0.01, 10)
                 .unit("rad/s"),
             Param::real("max_linear", 1.4, "linear speed limit (Scitos G5: 1.4 m/s)")
                 .range(0.01, 5)
                 .unit("m/s"),
             Param::real("max_angular", 3.49, "angular speed limit (Scitos G5: 200 deg/s)")
                 .range(0.01, 10)
                 .unit("rad/s"),
             Param::real("linear_accel", 1.0, "linear acceleration limit")
                 .range(0.01, 20)
                 .unit("m/s^2"),
             Param::real("angular_accel", 3.0, "angular acceleration limit")
                 .range(0.01, 50)
                 .unit("rad/s^2"),
             Param::real("rate", 20, "integration and odometry rate").range(1, 1000).unit("Hz"),
             Param::real("watchdog", 0.5, "stop this long after the last cmd_vel")
                 .range(0.01, 60)
                 .unit("s"),
             Param::real("goal_tolerance", 0.05, "a path ends this close to its goal")
                 .range(0.005, 1)
                 .unit("m"),
             Param::real("yaw_tolerance", 0.05, "and turned to the goal's heading this closely")
                 .range(0.005, 1)
                 .unit("rad"),
             Param::real(
                 "reached_xy", 0.25,
                 "a new goal this close to the robot is already reached (nav2's goal checker)")
                 .range(0, 2)
                 .unit("m"),
             Param::real("reached_yaw", 0.25, "and this close in heading")
                 .range(0, 3.2)
                 .unit("rad"),
             Param::real("bumper_release", 0.5,
                         "the bumper reads released this long after the last contact")
                 .range(0.01, 10)
                 .unit("s"),
             Param::string("frame_id", "map", "odometry frame, and the frame goals must be in"),
             Param::string("child_frame_id", "base_link", "robot frame (child_frame_id)")},
        .topics = {beckon::reads<geometry_msgs_msg_dds__PoseStamped_>(
                       "goal_pose", "rt/goal_pose", Qos::command,
                       "nav2 goal; one where the robot stands cancels the path"),
                   beckon::reads<geometry_msgs_msg_dds__Twist_>(
                       "cmd_vel", "rt/cmd_vel", Qos::command,
                       "direct velocity; a non-zero one cancels the path"),
                   beckon::writes<nav_msgs_msg_dds__Odometry_>("odom", "rt/odom", Qos::sensor,
                                                               "pose in the map frame and twist"),
                   beckon::writes<std_msgs_msg_dds__Bool_>("bumper", "rt/bumper", Qos::sensor,
                                                           "true while touching a wall")}};
  }

  void on_configure() override {
    const std::vector<double> start = param<std::vector<double>>("start");
    if (start.size() != 3 ||
        !std::all_of(start.begin(), start.end(), [](double v) { return std::isfinite(v); }))
      throw beckon::Refused("start must be [x, y, yaw_deg] with finite numbers");
    pose_ = {start[0], start[1], wrap_radians(beckon::geometry::radians(start[2]))};
    const std::string map_file = param<std::string>("map");
    if (map_file.empty()) {
      constexpr int kCells = 400;  // 20 m at 5 cm
      grid_.emplace(kCells, kCells, 0.05, beckon::nav::Point{pose_.x - 10, pose_.y - 10},
                    std::vector(kCells * kCells, beckon::nav::OccupancyGrid::Cell::free));
    } else {
      try {
        grid_ = beckon::nav::OccupancyGrid::load(map_file);
      } catch (const beckon::nav::MapError& e) {
        throw beckon::Refused(std::string("map: ") + e.what());  // names the file (and line)
      }
    }
    radius_ = param<double>("radius");
    path_margin_ = param<double>("path_margin");
    if (clearance(pose_.x, pose_.y) < radius_)
      throw beckon::Refused("start (" + fixed(pose_.x, 2) + ", " + fixed(pose_.y, 2) +
                            ") is within " + fixed(radius_, 2) + " m of a wall" +
                            (map_file.empty() ? "" : " of " + map_file));
    speed_ = param<double>("speed");
    turn_speed_ = param<double>("turn_speed");
    max_linear_ = param<double>("max_linear");
    max_angular_ = param<double>("max_angular");
    linear_accel_ = param<double>("linear_accel");
    angular_accel_ = param<double>("angular_accel");
    period_s_ = 1.0 / param<double>("rate");
    watchdog_ns_ = beckon::to_nanoseconds(param<double>("watchdog")).count();
    goal_tolerance_ = param<double>("goal_tolerance");
    yaw_tolerance_ = param<double>("yaw_tolerance");
    reached_xy_ = param<double>("reached_xy");
    reached_yaw_ = param<double>("reached_yaw");
    bumper_release_ns_ = beckon::to_nanoseconds(param<double>("bumper_release")).count();
    frame_id_ = param<std::string>("frame_id");
    child_frame_id_ = param<std::string>("child_frame_id");
    linear_ = angular_ = 0;
    route_.reset();
    twist_.reset();
    bumper_ = false;
    last_contact_ns_ = 0;

    odom_out_ = publisher<nav_msgs_msg_dds__Odometry_>("odom");
    bumper_out_ = publisher<std_msgs_msg_dds__Bool_>("bumper");
    subscribe<geometry_msgs_msg_dds__PoseStamped_>(
        "goal_pose", [this](const geometry_msgs_msg_dds__PoseStamped_& g) { on_goal(g); });
    subscribe<geometry_msgs_msg_dds__Twist_>(
        "cmd_vel", [this](const geometry_msgs_msg_dds__Twist_& t) { on_twist(t); });
    step_timer_ = every(beckon::to_nanoseconds(period_s_), [this] { step(); });
    log_info("map ", grid_->width(), "x", grid_->height(), " cells of ",
             fixed(grid_->resolution(), 3), " m; at x=", fixed(pose_.x, 2),
             " y=", fixed(pose_.y, 2));
  }

  void on_activate() override {
    last_step_ns_ = now_ns();
    publish_odometry();
  }

 private:
  struct Route {
    std::vector<beckon::nav::Point> waypoints;  // from the robot to the goal
    std::size_t next = 1;                       // the waypoint being driven to
    double goal_yaw = 0;
    bool turning = false;  // at the goal, turning to its heading
  };

  // --- inputs ----------------------------------------------------------------------------------

  void on_goal(const geometry_msgs_msg_dds__PoseStamped_& g) {
    const std::string_view frame = beckon::str(g.header_.frame_id_);
    if (!frame.empty() && frame != frame_id_) {
      reject("goal_pose", "frame '" + beckon::printable(frame, 40) + "' is not " + frame_id_);
      return;
    }
    const double yaw = beckon::geometry::yaw_of(g.pose_.orientation_);
    if (!std::isfinite(yaw)) {
      reject("goal_pose", "zero quaternion");
      return;
    }
    const beckon::nav::Point goal{g.pose_.position_.x_, g.pose_.position_.y_};
    twist_.reset();  // a goal pre-empts direct driving
    if (std::hypot(goal.x - pose_.x, goal.y - pose_.y) <= reached_xy_ &&
        std::fabs(wrap_radians(yaw - pose_.yaw)) <= reached_yaw_) {
      if (route_) log_info("path cancelled: the new goal is where the robot stands");
      route_.reset();
      return;
    }
    std::string why;
    const auto plan =
        beckon::nav::plan_path(*grid_, {pose_.x, pose_.y}, goal, radius_ + path_margin_, &why);
    if (!plan) {
      log_warn("no path to x=", fixed(goal.x, 2), " y=", fixed(goal.y, 2), ": ", why);
      route_.reset();
      return;
    }
    route_ = Route{plan->waypoints, 1, yaw, plan->waypoints.size() < 2};
    log_info("path to x=", fixed(goal.x, 2), " y=", fixed(goal.y, 2), ": ",
             fixed(plan->length_m, 2), " m, ", plan->waypoints.size(), " waypoints");
  }

  void on_twist(const geometry_msgs_msg_dds__Twist_& t) {
    const bool moving = t.linear_.x_ != 0 || t.angular_.z_ != 0;
    if (route_ && !moving)
      return;  // zero velocity does not cancel a path: a goal at the robot does
    if (route_) {
      log_info("path cancelled: driven by cmd_vel");
      route_.reset();
    }
    twist_ = Twist{t.linear_.x_, t.angular_.z_, now_ns()};
  }

  // --- simulation ------------------------------------------------------------------------------

  void step() {
    const std::int64_t now = now_ns();
    const double dt =
        std::clamp(static_cast<double>(now - last_step_ns_) * 1e-9, 0.0, 4 * period_s_);
    last_step_ns_ = now;
    double v = 0, w = 0;
    if (route_) {
      std::tie(v, w) = follow_route();
    } else if (twist_ && now - twist_->received_ns <= watchdog_ns_) {
      v = twist_->linear;
      w = twist_->angular;
    } else {
      twist_.reset();
    }
    linear_ = std::clamp(beckon::nav::ramp(linear_, v, linear_accel_ * dt), -max_linear_, max_linear_);
    angular_ = std::clamp(beckon::nav::ramp(angular_, w, angular_accel_ * dt), -max_angular_, max_angular_);
    integrate(dt, now);
    if (bumper_ && now - last_contact_ns_ > bumper_release_ns_) {
      bumper_ = false;
      log_info("bumper released");
    }
    publish_odometry();
    const std_msgs_msg_dds__Bool_ b{bumper_};
    bumper_out_.publish(b);  // every step: best effort may lose one
  }

  // The velocity that drives the route: turn on the spot at sharp corners, otherwise drive with a
  // heading correction, braking so the robot stops on the goal; then turn to the goal's heading.
  std::pair<double, double> follow_route() {
    Route& r = *route_;
    if (!r.turning) {
      while (r.next + 1 < r.waypoints.size() && distance_to(r.waypoints[r.next]) < kCornerReach)
        ++r.next;
      const beckon::nav::Point& target = r.waypoints[r.next];
      const double d = distance_to(target);
      if (r.next + 1 == r.waypoints.size() && d <= goal_tolerance_) {
        r.turning = true;
      } else {
        double remaining = d;
        for (std::size_t i = r.next + 1; i < r.waypoints.size(); ++i)
          remaining += std::hypot(r.waypoints[i].x - r.waypoints[i - 1].x,
                                  r.waypoints[i].y - r.waypoints[i - 1].y);
        const double error = wrap_radians(std::atan2(target.y - pose_.y, target.x - pose_.x) - pose_.yaw);
        const double w = std::clamp(kHeadingGain * error, -turn_speed_, turn_speed_);
        if (std::fabs(error) > kTurnInPlace)
          return {0, std::copysign(std::min(turn_speed_, stopping_speed(std::fabs(error), angular_accel_)),
                                   error)};
        // Slower through bends: the speed falls off with the heading error.
        const double v = std::min({speed_, stopping_speed(remaining - goal_tolerance_ / 2, linear_accel_),
                                   speed_ * std::cos(error)});
        return {std::max(v, 0.02), w};
      }
    }
    const double error = wrap_radians(r.goal_yaw - pose_.yaw);
    if (std::fabs(error) <= yaw_tolerance_) {
      log_info("goal reached: x=", fixed(pose_.x, 2), " y=", fixed(pose_.y, 2),
               " yaw=", fixed(beckon::geometry::degrees(pose_.yaw), 0), "deg");
      route_.reset();
      return {0, 0};
    }
    return {0, std::copysign(
                   std::min(turn_speed_, std::max(0.1, stopping_speed(std::fabs(error), angular_accel_))),
                   error)};
  }

  // Unicycle motion over dt on the exact arc; a step that would take the robot closer to a wall it
  // already touches (or into one) is not taken: the bumper reads pressed and the robot stands.
  void integrate(double dt, std::int64_t now) {
    if (linear_ == 0 && angular_ == 0) return;
    const Pose2D next = beckon::nav::drive(pose_, linear_, angular_, dt);
    const double before = clearance(pose_.x, pose_.y);
    const double after = clearance(next.x, next.y);
    if (after < radius_ && after < before - 1e-9) {
      if (!bumper_) log_warn("bumper: contact at x=", fixed(pose_.x, 2), " y=", fixed(pose_.y, 2));
      bumper_ = true;
      last_contact_ns_ = now;
      linear_ = angular_ = 0;
      if (route_) {
        log_warn("path aborted: the robot touched a wall");
        route_.reset();
      }
      return;
    }
    pose_ = next;
  }

  // Distance from (x, y) to the nearest occupied cell (or the map's edge) within twice the radius.
  double clearance(double x, double y) const {
    const beckon::nav::OccupancyGrid& g = *grid_;
    const double reach = 2 * radius_;
    const int cells = int(std::ceil(reach / g.resolution()));
    const auto [c0, r0] = g.cell_of({x, y});
    double best = reach;
    for (int dr = -cells; dr <= cells; ++dr)
      for (int dc = -cells; dc <= cells; ++dc) {
        const int c = c0 + dc, r = r0 + dr;
        if (g.inside(c, r) && g.at(c, r) != beckon::nav::OccupancyGrid::Cell::occupied) continue;
        const beckon::nav::Point centre = g.centre(c, r);
        // To the cell's nearest edge, not its centre: a wall is as thick as its cells.
        const double dx = std::max(std::fabs(centre.x - x) - g.resolution() / 2, 0.0);
        const double dy = std::max(std::fabs(centre.y - y) - g.resolution() / 2, 0.0);
        best = std::min(best, std::hypot(dx, dy));
      }
    return best;
  }

  double distance_to(const beckon::nav::Point& p) const {
    return std::hypot(p.x - pose_.x, p.y - pose_.y);
  }

  void publish_odometry() {
    beckon::Sample<nav_msgs_msg_dds__Odometry_> o;
    beckon::set_stamp(o->header_, now_ns(), frame_id_);
    beckon::assign(o->child_frame_id_, child_frame_id_);
    o->pose_.pose_.position_.x_ = pose_.x;
    o->pose_.pose_.position_.y_ = pose_.y;
    o->pose_.pose_.orientation_ = beckon::geometry::yaw_quaternion(pose_.yaw);
    o->twist_.twist_.linear_.x_ = linear_;
    o->twist_.twist_.angular_.z_ = angular_;
    odom_out_.publish(*o);
  }

  struct Twist {
    double linear = 0, angular = 0;
    std::int64_t received_ns = 0;
  };

  std::optional<beckon::nav::OccupancyGrid> grid_;
  double radius_ = 0.35;
  double path_margin_ = 0.15;
  double speed_ = 0.6, turn_speed_ = 1.2;
  double max_linear_ = 1.4, max_angular_ = 3.49;
  double linear_accel_ = 1, angular_accel_ = 3;
  double period_s_ = 0.05;
  std::int64_t watchdog_ns_ = 0;
  double goal_tolerance_ = 0.05, yaw_tolerance_ = 0.05;
  double reached_xy_ = 0.25, reached_yaw_ = 0.25;
  std::int64_t bumper_release_ns_ = 0;
  std::string frame_id_, child_frame_id_;

  Pose2D pose_;
  double linear_ = 0, angular_ = 0;
  std::optional<Route> route_;
  std::optional<Twist> twist_;
  bool bumper_ = false;
  std::int64_t last_contact_ns_ = 0;
  std::int64_t last_step_ns_ = 0;

  beckon::Publisher<nav_msgs_msg_dds__Odometry_> odom_out_;
  beckon::Publisher<std_msgs_msg_dds__Bool_> bumper_out_;
  beckon::Timer step_timer_;  // the simulation step, while configured
};

BECKON_PLUGIN(NavigationSim)
