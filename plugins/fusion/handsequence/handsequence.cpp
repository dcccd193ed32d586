// fusion.handsequence: seed 004's command layer. Hand poses (gesture.handpose) are confirmed by
// a 3-vote, gathered into sequences of one to three per hand and zone, and drive the state
// machine of a YAML file (lib/handsequence); each transition's action goes out as an Intent for
// the robot backend. While the robot is told to move, the command is repeated as a keep-alive as
// long as hand poses keep coming; when they stop, the robot is stopped.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "beckon/handsequence/machine.hpp"
#include "beckon/files/files.hpp"
#include "beckon/plugin.hpp"
#include "beckon/pointing/bodies.hpp"

#ifndef BECKON_HANDSEQUENCE_DIRS
#error "BECKON_HANDSEQUENCE_DIRS must name the folders of the shipped state machine"
#endif

namespace {

namespace fs = std::filesystem;
namespace hs = beckon::handsequence;

constexpr const char* kShippedMachine = "handsequence.yaml";
constexpr std::size_t kMaxBodies = 16;

fs::path machine_path(const std::string& configured) {
  if (!configured.empty()) return configured;
  if (auto found = beckon::files::find_in_folders(BECKON_HANDSEQUENCE_DIRS, kShippedMachine)) return *found;
  throw std::runtime_error(std::string("parameter 'machine' is empty and the shipped ") + kShippedMachine +
                           " was not found in " + BECKON_HANDSEQUENCE_DIRS);
}

// Commands that keep the robot moving until the next one: these need a keep-alive.
bool moves(const std::string& action) {
  return action == "forward" || action == "forward_left" || action == "forward_right" ||
         action == "turn_left" || action == "turn_right";
}

}  // namespace

class FusionHandsequence : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "fusion.handsequence",
        .kind = beckon::Kind::fusion,
        .version = "1.0.0",
        .description =
            "Seed 004's gesture commands: each hand pose confirmed by the most frequent of three "
            "classifications, sequences of 1 to 3 poses per hand and zone, and a YAML state "
            "machine whose transitions send robot commands (Charlie's, by default).",
        .license = "Apache-2.0",
        .params = {Param::path("machine", "",
                               "state machine (YAML); empty = the shipped configs/charlie/"
                               "handsequence.yaml (seed 004's Figure 16 with Table 7)"),
                   Param::string("initial_state", "",
                                 "the state each person starts in; empty = the machine's first "
                                 "(OFF, locked). Stale input still locks it"),
                   Param::real("min_confidence", 0.0,
                               "a pose voted with less confidence counts as no pose")
                       .range(0, 1),
                   Param::real("stale_after", 0.4,
                               "no hand pose for this long while the robot moves: stop it and "
                               "lock the machine (back to its initial state)")
                       .range(0.05, 10)
                       .unit("s"),
                   Param::real("keepalive_rate", 10,
                               "how often a moving command is repeated while poses arrive")
                       .range(1, 100)
                       .unit("Hz")},
        .topics = {
            beckon::reads<beckon_msg_HandPose>("handpose", "humans/bodies/handpose",
                                               beckon::Qos::sensor, "per body, hand and cloud"),
            beckon::writes<beckon_msg_Intent>("command", "beckon/command", beckon::Qos::command,
                                              "the machine's actions, and keep-alives")}};
  }

  void on_configure() override {
    const fs::path file = machine_path(param<std::string>("machine"));
    try {
      machine_ = hs::load(file);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("machine: ") + e.what());
    }
    initial_state_ = param<std::string>("initial_state");
    if (!initial_state_.empty()) {
      try {
        hs::Sequencer(machine_).start_in(initial_state_);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(std::string("initial_state: ") + e.what());
      }
    }
    min_confidence_ = param<double>("min_confidence");
    stale_after_ns_ = beckon::to_nanoseconds(param<double>("stale_after")).count();
    keepalive_period_ = beckon::to_nanoseconds(1.0 / param<double>("keepalive_rate"));
    bodies_.clear();
    current_.clear();
    log_info(machine_.states.size(), " states, ", machine_.transitions.size(), " transitions from ",
             file.string(), "; initial state ", machine_.states.front().name);
    command_ = publisher<beckon_msg_Intent>("command");
    subscribe<beckon_msg_HandPose>("handpose",
                                   [this](const beckon_msg_HandPose& h) { on_pose(h); });
  }

  void on_activate() override {
    keepalive_ = every(keepalive_period_, [this] { on_tick(); });
  }
  void on_deactivate() override {
    keepalive_ = {};
    if (moves(current_)) send("stop", -1, "deactivated");
    current_.clear();
    bodies_.clear();
  }
  void on_cleanup() override { bodies_.clear(); }

 private:
  void on_pose(const beckon_msg_HandPose& h) {
    const auto hand = beckon::pointing::parse_side(beckon::str(h.hand));
    if (!hand) {
      reject("handpose", "hand is neither left nor right");
      return;
    }
    const auto zone = beckon::pointing::parse_zone(beckon::str(h.zone)).value_or(hs::Zone::unknown);
    const std::string pose = h.rejected || h.confidence < min_confidence_
                                 ? std::string()
                                 : std::string(beckon::str(h.label));
    last_pose_ns_ = now_ns();
    hs::Sequencer& sequencer = bodies_.of(std::string(beckon::str(h.body_id)), [this] {
      hs::Sequencer fresh(machine_);
      if (!initial_state_.empty()) fresh.start_in(initial_state_);
      return fresh;
    });
    const double t = static_cast<double>(beckon::stamp_ns(h.header)) * 1e-9;
    const auto event = sequencer.observe(t, *hand, pose, zone, h.position.z_);
    if (!event) return;
    std::string sequence;
    for (const auto& p : event->sequence) sequence += (sequence.empty() ? "" : " ") + p;
    if (event->from != event->to)
      log_info(event->from, " -> ", event->to, " (", beckon::pointing::to_string(event->hand),
               " hand: ", sequence.empty() ? std::string("tilt") : sequence, ")");
    if (event->tilt_degrees >= 0)
      send("tilt", event->tilt_degrees, event->to);
    else if (!event->action.empty())
      send(event->action, -1, event->from + " -> " + event->to);
  }

  void on_tick() {
    if (!moves(current_)) return;
    if (now_ns() - last_pose_ns_ > stale_after_ns_) {
      log_warn("no hand pose for ", static_cast<double>(now_ns() - last_pose_ns_) * 1e-9,
               " s while '", current_, "': stopping the robot and locking the machine");
      send("stop", -1, "stale input");
      bodies_.for_each([](const std::string&, hs::Sequencer& sequencer) { sequencer.reset(); });
      return;
    }
    send(current_, -1, "keep-alive", /*quiet=*/true);
  }

  void send(const std::string& action, int tilt_degrees, const std::string& why,
            bool quiet = false) {
    beckon::Sample<beckon_msg_Intent> m;
    beckon::set_stamp(m->header, now_ns(), "");
    beckon::assign(m->action, action);
    beckon::Slots slots;
    if (tilt_degrees >= 0) slots.emplace_back("degrees", std::to_string(tilt_degrees));
    beckon::assign(m->slots, slots);
    m->confidence = 1.0;
    beckon::assign(m->modalities, std::vector<std::string>{"gesture"});
    beckon::assign(m->source, name());
    beckon::assign(m->text, why);
    if (!quiet)
      log_info("command ", action, tilt_degrees >= 0 ? " " + std::to_string(tilt_degrees) : "",
               " (", why, ")");
    current_ = action;
    if (!command_.publish(*m)) log_warn("could not publish a command");
  }

  hs::Machine machine_;
  std::string initial_state_;
  double min_confidence_ = 0;
  std::int64_t stale_after_ns_ = 400'000'000;
  beckon::nanoseconds keepalive_period_{100'000'000};
  beckon::pointing::BodyTable<hs::Sequencer> bodies_{kMaxBodies};
  std::int64_t last_pose_ns_ = 0;
  std::string current_;  // the last command sent
  beckon::Publisher<beckon_msg_Intent> command_;
  beckon::Timer keepalive_;
};

BECKON_PLUGIN(FusionHandsequence)
