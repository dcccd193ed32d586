// backend.charlie's decisions, apart from the bus and the network: which intents become which
// bytes (lib/charlie's Table 7 encoders), which are refused before the wire, which are only
// keep-alives, when the command source is stale, and what the robot's answers mean. Driven by
// the caller's clock (seconds), so every rule is tested without a socket or a timer.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "beckon/charlie/protocol.hpp"

namespace beckon::charlie_backend {

// One WebSocket binary message to send, and how the log names it ("5 63 191").
struct WireMessage {
  charlie::Bytes bytes;
  std::string text;
};

// What to do after an event: messages to send (in order) and lines to log.
struct Step {
  std::vector<WireMessage> send;
  std::vector<std::string> warnings;
  std::vector<std::string> notes;  // info
  // An answer of the robot that made sense (a read's result): "read_distance" -> "37".
  std::optional<std::pair<std::string, std::string>> answer;
};

// Names of an intent's slots and their text values, as the Intent message carries them.
using SlotMap = std::map<std::string, std::string, std::less<>>;

// "off" as the wire carries it: [1, 0].
WireMessage off_message();
// How a message reads in the log: "5 63 191", "51 7", "50 7 + 40 bytes of code"; bytes that do
// not decode are listed as they are.
std::string describe(const charlie::Bytes& bytes);

class Commander {
 public:
  // command_timeout_s: a moving robot whose command source said nothing for this long is stopped.
  explicit Commander(double command_timeout_s);

  // An intent from the command port at now_s.
  Step on_intent(std::string_view action, const SlotMap& slots, double now_s);
  // The periodic check (stale source).
  Step on_tick(double now_s);
  // The network client connected and has already sent OFF first (it always does).
  void on_connected(double now_s);
  void on_disconnected();
  // Deactivate or shutdown: OFF when connected (the client sends it before closing).
  Step on_shutdown();
  // A text message from the robot (the answer to a read) and a binary one (never expected).
  Step on_text(std::string_view text);
  Step on_binary(const charlie::Bytes& bytes);

  bool connected() const { return connected_; }
  // The robot was last told to move (or to run a script, which may move it).
  bool moving() const { return motion_ != Motion::stopped; }
  std::optional<int> tilt_degrees() const { return tilt_; }

 private:
  enum class Motion { stopped, driving, script };

  // The intent's meaning: what it puts on the wire, or why it cannot.
  struct Mapped {
    enum class Kind { motion, tilt, save_script, run_script, read } kind = Kind::motion;
    charlie::Bytes bytes;
    std::optional<charlie::Command> command;  // motion, tilt, read
  };
  Mapped map(std::string_view action, const SlotMap& slots) const;  // throws charlie::ProtocolError
  void stop_moving(Step& step, const std::string& why);
  void send(Step& step, charlie::Bytes bytes);

  double command_timeout_s_;
  bool connected_ = false;
  Motion motion_ = Motion::stopped;
  std::optional<charlie::Command> last_motion_;  // the last motion command sent
  std::optional<int> tilt_;                      // the last tilt sent on this connection
  std::string last_key_;         // the last intent (action and its values): repeats are keep-alives
  bool last_key_valid_ = false;  // it was not refused
  double last_command_s_ = 0;    // when the last valid intent (or its keep-alive) arrived
  std::string stopped_by_;   // why the backend stopped the robot itself (stale, lost connection)
  bool hold_noted_ = false;  // the "not resuming" note was logged for this stop
  std::deque<charlie::Code> pending_reads_;  // reads sent whose answers have not come yet
};

}  // namespace beckon::charlie_backend
