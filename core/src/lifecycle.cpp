#include "beckon/host/lifecycle.hpp"

namespace beckon::host {

std::string_view to_string(State s) {
  switch (s) {
    case State::unconfigured: return "unconfigured";
    case State::inactive: return "inactive";
    case State::active: return "active";
    case State::finalized: return "finalized";
  }
  return "?";
}

std::string_view to_string(Transition t) {
  switch (t) {
    case Transition::configure: return "configure";
    case Transition::activate: return "activate";
    case Transition::deactivate: return "deactivate";
    case Transition::cleanup: return "cleanup";
    case Transition::shutdown: return "shutdown";
  }
  return "?";
}

beckon_transition to_abi(Transition t) {
  switch (t) {
    case Transition::configure: return BECKON_TRANSITION_CONFIGURE;
    case Transition::activate: return BECKON_TRANSITION_ACTIVATE;
    case Transition::deactivate: return BECKON_TRANSITION_DEACTIVATE;
    case Transition::cleanup: return BECKON_TRANSITION_CLEANUP;
    case Transition::shutdown: return BECKON_TRANSITION_SHUTDOWN;
  }
  return BECKON_TRANSITION_SHUTDOWN;
}

bool allowed(State from, Transition t) {
  switch (t) {
    case Transition::configure: return from == State::unconfigured;
    case Transition::activate: return from == State::inactive;
    case Transition::deactivate: return from == State::active;
    case Transition::cleanup: return from == State::inactive;
    case Transition::shutdown: return from != State::finalized;
  }
  return false;
}

State after(State from, Transition t, Outcome outcome) {
  if (outcome == Outcome::error) return from;  // caller runs error processing next
  if (t == Transition::shutdown) return State::finalized;  // success or failure alike
  if (outcome == Outcome::failure) return from;
  switch (t) {
    case Transition::configure: return State::inactive;
    case Transition::activate: return State::active;
    case Transition::deactivate: return State::inactive;
    case Transition::cleanup: return State::unconfigured;
    case Transition::shutdown: return State::finalized;
  }
  return from;
}

State after_error_processing(Outcome outcome) {
  return outcome == Outcome::success ? State::unconfigured : State::finalized;
}

}  // namespace beckon::host
