// The ROS 2 managed-node state machine (rcl_lifecycle's default table), as pure data so it is
// tested on its own and the runtime only looks it up.
#pragma once

#include <optional>
#include <string_view>

#include "beckon/plugin_abi.h"

namespace beckon::host {

enum class State { unconfigured, inactive, active, finalized };
enum class Transition { configure, activate, deactivate, cleanup, shutdown };
enum class Outcome { success, failure, error };

std::string_view to_string(State s);
std::string_view to_string(Transition t);
beckon_transition to_abi(Transition t);

// Whether transition t may start from state `from`.
// (shutdown is allowed from unconfigured, inactive and active.)
bool allowed(State from, Transition t);

// Where an allowed transition ends. On error the caller runs error processing, whose outcome
// then decides with after_error_processing().
State after(State from, Transition t, Outcome outcome);
State after_error_processing(Outcome outcome);

}  // namespace beckon::host
