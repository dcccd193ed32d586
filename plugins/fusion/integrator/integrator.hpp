// The decision core of fusion.integrator (seed 000 §V): speech intents, gestures, pointings and
// speaker directions in, robot commands out. No DDS and no clock of its own: every call carries
// the host time, so each rule and timing edge can be tested deterministically. The plugin
// (fusion_integrator.cpp) feeds it from the bus and calls advance() when deadline() is due.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace beckon::fusion {

// What a person can ask for. go_there and come_here are complementary: they need a direction
// from another source (a pointing, the speaker's direction) before they mean anything.
enum class Command { forward, backward, left, right, slower, faster, stop, go_there, come_here };

std::string_view to_string(Command c);
std::optional<Command> command_named(std::string_view name);
bool is_complementary(Command c);

using Slots = std::vector<std::pair<std::string, std::string>>;

// Word/label -> command tables as the config gives them (name -> command name). Throws
// std::invalid_argument naming the parameter and the entry when a value is not a command, a key
// is empty, or (gestures) a value is complementary: those need speech ("go" + a pointing).
std::map<std::string, Command> parse_mapping(const std::map<std::string, std::string>& table,
                                             std::string_view param, bool gestures);

struct Config {
  double window_s = 3.0;  // how long a command waits for the other modality (or its complement)
  double min_confidence = 0.3;   // inputs below this are ignored (NaN too)
  double tie_margin = 0.05;      // conflicting confidences this close are a near-tie
  double go_distance = 0;        // m put in `go`'s distance slot when speech gave none; 0 = none
  double approach_distance = 0;  // m, the same for `approach`
  bool pointing_suppresses_gesture = true;  // a gesture segment holding a pointing is that pointing
  std::map<std::string, Command> speech;    // intent action -> command
  std::map<std::string, Command> gestures;  // gesture label -> command
};

// Throws std::invalid_argument when a number is out of range or both tables are empty.
void validate(const Config& config);

struct SpeechInput {  // one beckon::msg::Intent from a speech or text recogniser
  std::string action;
  double confidence = 0;
  std::string modality;  // "speech", "text"; empty = "speech"
  Slots slots;  // distance (m), angle (deg), speaker_azimuth (deg, + = left), others ignored
  std::string text;
};

struct GestureInput {  // one beckon::msg::Gesture
  std::string label;
  double confidence = 0;
  bool rejected = false;
  std::string reason;
  std::vector<std::pair<std::string, double>> distribution;  // label -> probability
  std::int64_t start_ns = 0;  // the segment, in skeleton time (as Pointing.header.stamp)
  std::int64_t end_ns = 0;
};

struct PointingInput {   // one beckon::msg::Pointing
  double angle_rad = 0;  // seed 000: negative = to the left
  double confidence = 0;
  std::int64_t stamp_ns = 0;  // skeleton time of the frame that completed the hold
  std::string hand;
};

struct DirectionInput {    // one beckon::msg::SoundDirection
  double azimuth_rad = 0;  // positive = to the left
  double confidence = 0;
};

// One robot command, in backend vocabulary (forward, backward, left, right, go, approach, stop,
// slower, faster) with its slots as decimal text.
struct Decision {
  std::string action;
  Slots slots;
  double confidence = 0;
  std::vector<std::string> modalities;
  std::string text;  // what was fused, for logs and feedback
};

struct Note {
  enum class Level { debug, info, warn } level = Level::info;
  std::string text;
};

struct Output {
  std::vector<Decision> decisions;  // in the order they are to be published
  std::vector<Note> notes;          // why inputs were ignored, dropped or absorbed
};

class Integrator {
 public:
  explicit Integrator(Config config);  // validates (throws std::invalid_argument)

  // Each call first expires whatever was due by now_ns (host time, ns), then handles the input.
  Output speech(const SpeechInput& in, std::int64_t now_ns);
  Output gesture(const GestureInput& in, std::int64_t now_ns);
  Output pointing(const PointingInput& in, std::int64_t now_ns);
  Output direction(const DirectionInput& in, std::int64_t now_ns);
  // Expire the pending command when its window has closed by now_ns.
  Output advance(std::int64_t now_ns);
  // When advance() has something to do; nullopt when nothing is pending.
  std::optional<std::int64_t> deadline() const;
  // Forget everything pending (deactivate).
  void reset();

  const Config& config() const { return config_; }

 private:
  enum class Source { speech, gesture };
  struct Candidate {
    Source source;
    Command command;
    double confidence;
    std::int64_t at_ns;                 // arrival (host time)
    std::string modality;               // speech: the intent's; gesture: "gesture"
    std::string what;                   // for text: "speech 'go forward'" / "gesture forward_punch"
    Slots slots;                        // speech: validated distance / angle
    std::optional<double> azimuth_deg;  // speech: speaker_azimuth slot
    std::vector<std::pair<std::string, double>> distribution;  // gesture
    bool pointing_movement = false;  // gesture: its segment holds a pointing no "go" has used yet
  };
  struct Timed {
    double value;  // rad
    double confidence;
    std::int64_t at_ns;  // arrival
  };

  void accept(Candidate c, Output& out);
  void stop_now(const Candidate& c, Output& out);
  void decide(Output& out);
  void resolve_conflict(Output& out);
  bool try_complement(Output& out);
  void expire(Output& out);
  void emit(Decision d, Output& out);
  Decision primary(const Candidate& c) const;
  double share_of(Command c, const Candidate& gesture) const;
  bool fresh(std::int64_t at_ns, std::int64_t now_ns) const;
  std::int64_t window_ns() const;

  Config config_;
  std::optional<Candidate> speech_;
  std::optional<Candidate> gesture_;
  std::int64_t deadline_ns_ = 0;                   // valid while speech_ or gesture_ is pending
  std::optional<Timed> pointing_;                  // latest usable pointing, consumed by a go
  std::optional<Timed> direction_;                 // latest usable speaker direction
  std::optional<std::int64_t> pointing_stamp_ns_;  // skeleton stamp of the latest pointing
  struct StopSeen {
    Source source;
    std::int64_t at_ns;
  };
  std::optional<StopSeen> last_stop_;  // the last forwarded stop, until anything else is forwarded
};

}  // namespace beckon::fusion
