#include "beckon/handsequence/machine.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "beckon/text/diagnostic.hpp"

namespace beckon::handsequence {

using pointing::parse_side;
using pointing::parse_zone;
using pointing::to_string;

namespace {
// Poses count above the neck and between neck and hips; below the hips, or where the zone is
// unknown, a hand rests.
bool counts(Zone zone) { return zone == Zone::above_neck || zone == Zone::neck_to_hips; }
}  // namespace

std::optional<std::string> Voter::add(const std::string& label) {
  window_[static_cast<std::size_t>(count_++)] = label;
  if (count_ < 3) return std::nullopt;
  count_ = 0;
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t j = i + 1; j < 3; ++j)
      if (window_[i] == window_[j]) return window_[i];
  return std::string();
}

namespace {

// Collects the problems of one file, each at its node's line.
struct Reader {
  std::string file;
  std::vector<text::Diagnostic> problems;

  void error(const YAML::Node& at, const std::string& message) {
    const YAML::Mark mark = at.Mark();
    problems.push_back({file, mark.line >= 0 ? mark.line + 1 : 0,
                        mark.column >= 0 ? mark.column + 1 : 0, message});
  }
  std::string scalar(const YAML::Node& node, const std::string& what) {
    if (!node.IsScalar()) {
      error(node, what + " must be a word");
      return {};
    }
    return node.as<std::string>();
  }
  std::vector<std::string> words(const YAML::Node& node, const std::string& what) {
    std::vector<std::string> out;
    if (node.IsScalar()) return {node.as<std::string>()};
    if (!node.IsSequence()) {
      error(node, what + " must be a word or a list of words");
      return out;
    }
    for (const YAML::Node& item : node) out.push_back(scalar(item, what));
    return out;
  }
  template <typename T>
  T number(const YAML::Node& node, const std::string& what, T low, T high) {
    try {
      const T value = node.as<T>();
      if (value >= low && value <= high) return value;
    } catch (const YAML::Exception&) {
    }
    std::ostringstream range;
    range << what << " must be a number from " << low << " to " << high;
    error(node, range.str());
    return low;
  }
  void unknown_keys(const YAML::Node& map, std::initializer_list<const char*> known,
                    const std::string& what) {
    for (const auto& entry : map) {
      const std::string key = entry.first.as<std::string>();
      if (std::none_of(known.begin(), known.end(), [&](const char* k) { return key == k; }))
        error(entry.first, "unknown key '" + key + "' in " + what);
    }
  }
};

std::optional<Tilt> read_tilt(Reader& r, const YAML::Node& node) {
  if (!node.IsMap()) {
    r.error(node,
            "tilt must be a map (hand, pose, zone, cm_per_step, degrees_per_step, max_degrees, "
            "start_degrees, reverse_hysteresis)");
    return std::nullopt;
  }
  r.unknown_keys(
      node,
      {"hand", "pose", "zone", "cm_per_step", "degrees_per_step", "max_degrees", "start_degrees",
       "reverse_hysteresis"},
      "tilt");
  Tilt t;
  if (node["hand"]) {
    const auto hand = parse_side(r.scalar(node["hand"], "tilt hand"));
    if (!hand) r.error(node["hand"], "tilt hand must be left or right");
    t.hand = hand.value_or(Hand::left);
  }
  if (!node["pose"])
    r.error(node, "tilt needs the pose that tilts the camera");
  else
    t.pose = r.scalar(node["pose"], "tilt pose");
  if (node["zone"]) {
    const auto zone = parse_zone(r.scalar(node["zone"], "tilt zone"));
    if (!zone || !counts(*zone))
      r.error(node["zone"], "tilt zone must be above_neck or neck_to_hips");
    t.zone = zone.value_or(Zone::above_neck);
  }
  if (node["cm_per_step"]) t.cm_per_step = r.number(node["cm_per_step"], "cm_per_step", 0.1, 100.0);
  if (node["degrees_per_step"])
    t.degrees_per_step = r.number(node["degrees_per_step"], "degrees_per_step", 1, 90);
  if (node["max_degrees"]) t.max_degrees = r.number(node["max_degrees"], "max_degrees", 1, 255);
  if (node["start_degrees"])
    t.start_degrees = r.number(node["start_degrees"], "start_degrees", 0, t.max_degrees);
  if (node["reverse_hysteresis"])
    t.reverse_hysteresis = r.number(node["reverse_hysteresis"], "reverse_hysteresis", 0.0, 0.9);
  return t;
}

bool begins(const std::vector<std::string>& sequence, const std::vector<std::string>& prefix) {
  return prefix.size() <= sequence.size() &&
         std::equal(prefix.begin(), prefix.end(), sequence.begin());
}

bool holds(const Transition& t, const std::string& state, const std::string& initial) {
  for (const std::string& f : t.from)
    if (f == state || (f == "*" && state != initial)) return true;
  return false;
}

bool overlap(const std::optional<Hand>& a, const std::optional<Hand>& b) {
  return !a || !b || *a == *b;
}
bool overlap(const std::optional<Zone>& a, const std::optional<Zone>& b) {
  return !a || !b || *a == *b;
}

std::string joined(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : " ") + w;
  return out;
}

// Two transitions of one state, hand and zone where one sequence begins the other: the shorter
// fires as soon as it is complete, so the longer could never fire.
void check_prefixes(Reader& r, const Machine& m, const YAML::Node& transitions) {
  const std::string initial = m.states.front().name;
  for (std::size_t i = 0; i < m.transitions.size(); ++i)
    for (std::size_t j = 0; j < m.transitions.size(); ++j) {
      const Transition& a = m.transitions[i];
      const Transition& b = m.transitions[j];
      if (i == j || a.sequence.size() > b.sequence.size() ||
          (a.sequence.size() == b.sequence.size() && i > j))
        continue;
      if (!overlap(a.hand, b.hand) || !overlap(a.zone, b.zone) || !begins(b.sequence, a.sequence))
        continue;
      for (const State& s : m.states)
        if (holds(a, s.name, initial) && holds(b, s.name, initial)) {
          r.error(transitions[j], "in state " + s.name + ", the sequence '" + joined(b.sequence) +
                                      "' begins with '" + joined(a.sequence) +
                                      "' of the transition at line " + std::to_string(a.line) +
                                      ", which would always fire first");
          break;
        }
    }
}

}  // namespace

Machine parse(const std::string& yaml, const std::string& file_name) {
  Reader r{file_name, {}};
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::ParserException& e) {
    throw text::DiagnosticError({{file_name, e.mark.line + 1, e.mark.column + 1, e.msg}});
  }
  if (!root.IsMap())
    throw text::DiagnosticError(
        {{file_name, 0, 0, "a hand-sequence machine is a map (states, transitions, reset_s)"}});
  r.unknown_keys(root, {"states", "transitions", "reset_s"}, "the machine");
  Machine m;
  if (root["reset_s"]) m.reset_s = r.number(root["reset_s"], "reset_s", 0.0, 3600.0);
  std::set<std::string> names;
  const YAML::Node states = root["states"];
  if (!states || !states.IsSequence() || states.size() == 0) {
    r.error(states ? states : root,
            "states must be a list of state names (the first is the initial state)");
  } else {
    for (const YAML::Node& s : states) {
      State state;
      if (s.IsMap()) {
        r.unknown_keys(s, {"name", "tilt"}, "a state");
        if (!s["name"])
          r.error(s, "a state needs a name");
        else
          state.name = r.scalar(s["name"], "a state's name");
        if (s["tilt"]) state.tilt = read_tilt(r, s["tilt"]);
      } else {
        state.name = r.scalar(s, "a state");
      }
      if (state.name == "*") r.error(s, "'*' stands for every state; it cannot be a state's name");
      if (!state.name.empty() && !names.insert(state.name).second)
        r.error(s, "state " + state.name + " is listed twice");
      m.states.push_back(std::move(state));
    }
  }
  const YAML::Node transitions = root["transitions"];
  if (!transitions || !transitions.IsSequence()) {
    r.error(transitions ? transitions : root, "transitions must be a list");
  } else {
    for (const YAML::Node& node : transitions) {
      Transition t;
      t.line = node.Mark().line + 1;
      if (!node.IsMap()) {
        r.error(node, "a transition is a map (from, hand, zone, sequence, to, action)");
        m.transitions.push_back(t);
        continue;
      }
      r.unknown_keys(node, {"from", "hand", "zone", "sequence", "to", "action"}, "a transition");
      for (const char* key : {"from", "sequence", "to"})
        if (!node[key]) r.error(node, std::string("a transition needs '") + key + "'");
      if (node["from"]) t.from = r.words(node["from"], "from");
      for (const std::string& f : t.from)
        if (f != "*" && !names.count(f)) r.error(node["from"], "unknown state '" + f + "'");
      if (node["hand"]) {
        const std::string hand = r.scalar(node["hand"], "hand");
        if (hand != "any") {
          t.hand = parse_side(hand);
          if (!t.hand) r.error(node["hand"], "hand must be left, right or any, not '" + hand + "'");
        }
      }
      if (node["zone"]) {
        const std::string zone = r.scalar(node["zone"], "zone");
        if (zone != "any") {
          t.zone = parse_zone(zone);
          if (!t.zone || !counts(*t.zone))
            r.error(node["zone"],
                    "zone must be above_neck, neck_to_hips or any (a hand below the hips rests), "
                    "not '" +
                        zone + "'");
        }
      }
      if (node["sequence"]) {
        t.sequence = r.words(node["sequence"], "sequence");
        if (t.sequence.empty() || t.sequence.size() > 3)
          r.error(node["sequence"], "a sequence has 1 to 3 poses");
        for (const std::string& p : t.sequence)
          if (p.empty()) r.error(node["sequence"], "a pose name cannot be empty");
      }
      if (node["to"]) {
        t.to = r.scalar(node["to"], "to");
        if (!names.count(t.to)) r.error(node["to"], "unknown state '" + t.to + "'");
      }
      if (node["action"]) t.action = r.scalar(node["action"], "action");
      m.transitions.push_back(std::move(t));
    }
  }
  if (r.problems.empty()) check_prefixes(r, m, transitions);
  if (!r.problems.empty()) throw text::DiagnosticError(std::move(r.problems));
  std::set<std::string> poses;
  for (const Transition& t : m.transitions) poses.insert(t.sequence.begin(), t.sequence.end());
  for (const State& s : m.states)
    if (s.tilt) poses.insert(s.tilt->pose);
  m.poses.assign(poses.begin(), poses.end());
  return m;
}

Machine load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw text::DiagnosticError({{file.string(), 0, 0, "cannot read the file"}});
  std::stringstream text;
  text << in.rdbuf();
  return parse(text.str(), file.string());
}

Sequencer::Sequencer(Machine machine) : machine_(std::move(machine)) { reset(); }

void Sequencer::reset() {
  state_ = machine_.states.front().name;
  hands_ = {};
  tilt_degrees_ = 45;
  for (const State& s : machine_.states)
    if (s.tilt) tilt_degrees_ = s.tilt->start_degrees;
}

void Sequencer::start_in(const std::string& state) {
  std::string names;
  for (const State& s : machine_.states) {
    if (s.name == state) {
      reset();
      state_ = state;
      return;
    }
    names += (names.empty() ? "" : ", ") + s.name;
  }
  throw std::invalid_argument("no state '" + state + "' in the machine (" + names + ")");
}

const State& Sequencer::current() const {
  for (const State& s : machine_.states)
    if (s.name == state_) return s;
  return machine_.states.front();
}

std::optional<Event> Sequencer::observe(double t, Hand hand, const std::string& pose, Zone zone,
                                        double height_m) {
  HandState& h = hands_[index(hand)];
  if (machine_.reset_s > 0 && !h.sequence.empty() && t - h.last_t > machine_.reset_s)
    h.sequence.clear();
  if (!counts(zone)) {  // a resting hand drops what it had begun
    h.sequence.clear();
    h.last.clear();
    h.voter.clear();
    h.end_tilt();
    return std::nullopt;
  }
  std::optional<Event> tilted = tilt(hand, pose, zone, height_m);
  const std::optional<std::string> vote = h.voter.add(pose);
  if (vote) {
    if (std::optional<Event> fired = confirmed(t, hand, *vote, zone)) return fired;
  }
  return tilted;
}

std::optional<Event> Sequencer::confirmed(double t, Hand hand, const std::string& pose, Zone zone) {
  HandState& h = hands_[index(hand)];
  if (pose.empty()) {  // no pose: a break, so the same pose may follow again
    h.last.clear();
    return std::nullopt;
  }
  if (pose == h.last) return std::nullopt;  // held, already counted
  h.last = pose;
  if (h.sequence_zone != zone) h.sequence.clear();
  h.sequence.push_back(pose);
  h.sequence_zone = zone;
  h.last_t = t;
  return match(hand);
}

std::optional<Event> Sequencer::match(Hand hand) {
  HandState& h = hands_[index(hand)];
  const std::string& initial = machine_.states.front().name;
  const auto applies = [&](const Transition& tr) {
    return holds(tr, state_, initial) && (!tr.hand || *tr.hand == hand) &&
           (!tr.zone || tr.zone == h.sequence_zone);
  };
  // The longest tail of the sequence that completes a transition fires; a tail that begins one
  // waits for the rest; a pose that begins nothing is dropped.
  for (std::size_t drop = 0; drop < h.sequence.size(); ++drop) {
    const std::vector<std::string> tail(h.sequence.begin() + static_cast<std::ptrdiff_t>(drop),
                                        h.sequence.end());
    bool begun = false;
    for (const Transition& tr : machine_.transitions) {
      if (!applies(tr)) continue;
      if (tr.sequence == tail) {
        Event e{state_, tr.to, tr.action, -1, tail, hand};
        state_ = tr.to;
        for (HandState& each : hands_) {
          each.sequence.clear();
          each.end_tilt();
        }
        return e;
      }
      begun = begun || begins(tr.sequence, tail);
    }
    if (begun) {
      h.sequence = tail;
      return std::nullopt;
    }
  }
  h.sequence.clear();
  return std::nullopt;
}

std::optional<Event> Sequencer::tilt(Hand hand, const std::string& pose, Zone zone,
                                     double height_m) {
  const std::optional<Tilt>& spec = current().tilt;
  if (!spec || hand != spec->hand) return std::nullopt;
  HandState& h = hands_[index(hand)];
  if (pose != spec->pose || zone != spec->zone || !std::isfinite(height_m)) {
    // A vote's worth of frames without the pose ends the tilt (the next starts where the camera
    // is); one misclassified frame does not move the origin.
    if (++h.tilt_misses >= 3) h.end_tilt();
    return std::nullopt;
  }
  h.tilt_misses = 0;
  // The median of the last three heights: one frame's tracking jitter does not move the camera.
  h.tilt_heights.push_back(height_m);
  if (h.tilt_heights.size() > 3) h.tilt_heights.erase(h.tilt_heights.begin());
  std::vector<double> sorted = h.tilt_heights;
  std::sort(sorted.begin(), sorted.end());
  const double height = sorted.size() == 2 ? (sorted[0] + sorted[1]) / 2 : sorted[sorted.size() / 2];
  if (!h.tilt_origin_m) {
    h.tilt_origin_m = height;
    h.tilt_origin_degrees = tilt_degrees_;
    return std::nullopt;
  }
  // Whole steps towards zero; the nudge keeps a move of exactly k steps (1.52 - 1.50 m) from
  // landing a rounding error short of k.
  const double moved = (height - *h.tilt_origin_m) * 100.0 / spec->cm_per_step;
  const auto whole = [](double m) { return static_cast<int>(std::trunc(m + std::copysign(1e-9, m))); };
  const int steps = whole(moved);
  if (steps == h.tilt_steps) return std::nullopt;
  const int direction = steps > h.tilt_steps ? 1 : -1;
  // Going on the same way moves at the boundary; turning back needs the hysteresis beyond it.
  if (h.tilt_direction != 0 && direction != h.tilt_direction &&
      whole(moved - direction * spec->reverse_hysteresis) == h.tilt_steps)
    return std::nullopt;
  h.tilt_steps = steps;
  h.tilt_direction = direction;
  const int degrees =
      std::clamp(h.tilt_origin_degrees + steps * spec->degrees_per_step, 0, spec->max_degrees);
  if (degrees == tilt_degrees_) return std::nullopt;
  tilt_degrees_ = degrees;
  return Event{state_, state_, "tilt", degrees, {pose}, hand};
}

}  // namespace beckon::handsequence
