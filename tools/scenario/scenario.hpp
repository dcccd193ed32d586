// Scenarios: timed speech and skeleton input for a deployment, and what the robot must do.
// `beckon eval scenario` reads them (docs/scenarios.md has the format):
//
//   beckon-scenario: 1
//   deployment: ../turtlebot-sim.yaml
//   cases:
//     - name: go-then-point
//       events: [{at: 0.5, say: go}, {at: 2.0, point: 30}]
//       expect: [{action: go, angle: -30}]
//
// For each case the runner writes the audio track (a WAV) and the skeleton track (a beckon
// recording), runs the deployment on them under the replay clock with a bus log, and checks the
// commands and the final odometry in the log against the case's expectations.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "beckon/json.hpp"
#include "beckon/skeleton/msr_action3d.hpp"

namespace beckon::scenario {

// Every problem with a scenario file: the message starts with file:line:column.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Event {
  enum class Kind { say, speech, skeleton, point, gesture };
  Kind kind = Kind::say;
  double at_s = 0;                  // from the start of the case
  std::string text;                 // say: the words espeak-ng speaks
  std::filesystem::path file;       // speech: audio file; skeleton: MSR Action3D clip or recording
  double angle_deg = 0;             // point: seed 000's angle, negative = to the sensor's left
  double hold_s = 1.5;              // point: how long the arm is held
  double down_deg = 20;             // point: the arm's angle below horizontal
  std::string gesture;              // gesture: a synthetic gesture's label (synthetic_gestures())
  int variant = 7;                  // gesture: which variation (templates are made from 0..4)
  std::string where;                // "file:line" of the event, for messages
};

// One command the deployment must publish, in order.
struct ExpectedCommand {
  std::string action;
  std::optional<double> angle_deg, distance_m;
  double angle_tolerance_deg = 5, distance_tolerance_m = 0.05;
  std::vector<std::string> modalities;  // when given: exactly these contributed (any order)
  std::map<std::string, double> numbers;  // slots: {degrees: 50}: these slots, within 1e-6
};

// A conflict (Table I case 4): one command, the one of the more confident modality.
struct ExpectedWinner {
  std::string speech, gesture;  // the commands each modality was given
  double tie_margin = 0.05;     // closer confidences than this: either may win
};

struct ExpectedPose {
  std::optional<double> x, y, yaw_deg;
  double tolerance_m = 0.05, yaw_tolerance_deg = 3;
};

struct Case {
  std::string name, group;  // group: agreeing, conflicting, complementary, single, ... (reports)
  std::vector<Event> events;
  std::vector<ExpectedCommand> expect;  // exactly these commands (empty: none at all)
  std::optional<ExpectedWinner> winner;  // instead of expect
  std::optional<ExpectedPose> pose;
  std::filesystem::path person;         // an MSR clip whose first frame is the body; empty: built in
  std::vector<std::string> set;         // --set inst.param=value for this case only
  std::string where;
};

struct Scenario {
  std::filesystem::path file;
  std::filesystem::path deployment;
  std::string audio_instance = "recordings";  // an audio.file instance: its `input` gets the track
  std::string skeleton_instance = "camera";   // a skeleton.file instance: likewise
  // `inputs: none`: the deployment's own sensors make the input (a scripted sensor, set per case
  // with `set`); no tracks are written and cases have no events.
  bool own_inputs = false;
  std::string clock = "replay";  // or realtime
  std::string command_topic = "beckon/command";
  std::string intent_topic = "beckon/intent";
  std::string gesture_topic = "humans/bodies/gesture";
  std::string odometry_topic = "rt/odom";
  std::vector<std::string> set;  // --set inst.param=value for every case
  double tail_s = 1.0;           // input after the last event (silence, the person standing)
  std::filesystem::path world;   // a world file (world.objects) whose objects the path plots show
  std::vector<Case> cases;
};

// Relative paths resolve against the scenario's folder.
Scenario read_scenario(const std::filesystem::path& file);

// Runs a program (no shell; PATH searched) with its output in `log` and `env` (NAME=value) set
// over this process's environment; waits at most timeout_s (0: as long as it takes). The exit
// code; -1 when it was killed for taking too long, -2 when it could not be started.
int run_program(const std::vector<std::string>& args, const std::filesystem::path& log,
                const std::vector<std::string>& env = {}, double timeout_s = 0);

// --- the tracks -------------------------------------------------------------------------

inline constexpr int kAudioRate = 16000;
inline constexpr double kSkeletonRate = 15;  // frames per second, as MSR Action3D and the Kinect v1

// A person standing at rest 2.5 m in front of the sensor, arms down (REP 103 sensor frame).
skeleton::SkeletonFrame standing_pose();
// `body` pointing with the arm on the side of the angle (its own left arm for a positive angle,
// to the sensor's right), 20 degrees below horizontal; `amount` 0..1 moves from rest to pointing.
skeleton::SkeletonFrame pointing_pose(const skeleton::SkeletonFrame& body, double angle_deg, double amount,
                                      double down_deg = 20);

// Arm gestures made from kinematics, for machines without recorded clips: labels as MSR Action3D
// names them (high_arm_wave, forward_punch, horizontal_arm_wave, side_boxing), so fusion's default
// table applies. A variant changes speed, size and a small deterministic jitter. Frames at
// kSkeletonRate, from `body` back to `body`.
const std::vector<std::string>& synthetic_gestures();
std::vector<skeleton::SkeletonFrame> synthetic_gesture(const std::string& label, const skeleton::SkeletonFrame& body,
                                                      int variant);

struct Tracks {
  std::filesystem::path audio, skeleton;
  double duration_s = 0;
};
// Writes <dir>/audio.wav (16 kHz mono) and <dir>/skeleton.jsonl for one case, tail_s of silence
// with the person standing after the last event. espeak-ng makes
// the `say` events. Throws ScenarioError naming the event for a file that cannot be read.
Tracks write_tracks(const Case& c, double tail_s, const std::filesystem::path& dir);

// A session: every case of the scenario one after another in one run, gap_s of silence and
// standing between them, case i starting at starts[i] — one recogniser that has been listening,
// as on a robot a person talks to for a while (a fresh run per case is always a cold start).
struct Session {
  Tracks tracks;
  std::vector<double> starts;
};
Session write_session(const Scenario& s, double gap_s, const std::filesystem::path& dir);

// --- checking ---------------------------------------------------------------------------

struct Command {
  double t_s = 0;
  std::string action;
  std::optional<double> angle_deg, distance_m;
  double confidence = 0;
  std::vector<std::string> modalities;
  std::map<std::string, std::string> slots;
  std::string text;
};

struct Observed {
  std::vector<Command> commands;
  std::vector<std::string> heard;  // intents: "action (confidence)"
  std::vector<std::string> seen;   // gestures: "label (confidence)" or "label rejected: reason"
  double best_intent_confidence = -1, best_gesture_confidence = -1;
  std::optional<double> x, y, yaw_deg;  // last odometry
  struct Pose {
    double t_s, x, y, yaw_rad;
  };
  std::vector<Pose> path;  // every odometry sample, in time order
  struct Stamp {
    double t_s, confidence;  // confidence -1: a rejected gesture
  };
  std::vector<Stamp> heard_at, seen_at;  // same order as heard and seen
};
// Reads the bus log of one run. A command whose text is "keep-alive" repeats the one before it
// (fusion.handsequence re-sends a moving command so a backend's stale timer does not stop the
// robot): it is not a new command.
Observed read_bus_log(const Scenario& s, const std::filesystem::path& bus_log);
// What happened from from_s (inclusive) to to_s: one case of a session.
Observed slice(const Observed& o, double from_s, double to_s);

struct Verdict {
  bool pass = false;
  std::vector<std::string> problems;  // why not, one line each
};
Verdict judge(const Case& c, const Observed& o);

std::string describe(const Command& c);  // "go angle=-30 distance=1 (0.81, speech+pointing)"

}  // namespace beckon::scenario
