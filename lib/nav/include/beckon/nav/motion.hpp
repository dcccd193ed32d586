// How a differential-drive (unicycle) base moves: the kinematics that backend.diffdrive_sim and
// backend.navigation_sim simulate, and the ramps and braking speeds every backend commands.
#pragma once

#include "beckon/geometry/pose.hpp"

namespace beckon::nav {

// current moved towards target by at most max_step (an acceleration ramp over one step).
double ramp(double current, double target, double max_step);

// The pose after dt seconds at constant linear (m/s) and angular (rad/s) velocity, on the exact
// arc (a straight line when the turn is negligible); the heading stays in [-pi, pi].
geometry::Pose2D drive(const geometry::Pose2D& pose, double linear, double angular, double dt);

// The fastest speed that can still brake to zero within `remaining` at `accel`: sqrt(2 a d).
double stopping_speed(double remaining, double accel);

// The same for a controller that changes its speed once per step of dt: the fastest v such that
// moving at v and then braking at accel one step at a time (v - a dt, v - 2 a dt, ... > 0)
// covers at most `remaining`. (sqrt(2 a d) would need harder braking than accel in the last steps.)
double braking_speed(double remaining, double accel, double dt);

}  // namespace beckon::nav
