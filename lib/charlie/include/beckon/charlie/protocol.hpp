// Charlie's byte API (seed 004, sections 2.2, 2.3 and 3.1, Table 7). A binary WebSocket message
// is one of:
//   direct commands: [N, code, params..., code, params..., ...]   N = 1 .. 49 commands
//   save a script:   [50, slot, code bytes...]                      slot 0 .. 255
//   run a script:    [51, slot]
// A command's code fixes how many parameter bytes follow it (0 to 2). The first byte tells the
// kinds apart, so a direct message carries at most 49 commands (50 and 51 are the script kinds).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace beckon::charlie {

using Bytes = std::vector<std::uint8_t>;

// The direct command codes beckon knows. Others are refused: sending a code the robot may treat
// as something else is how a robot moves unexpectedly.
enum class Code : std::uint8_t {
  stop = 0,            // stop the motors (Table 7: OFF)
  forward = 1,         // both motors at SPEED / 255 (Table 7: 1 191, 75 %)
  motors = 5,          // left at L / 255, right at R / 255 (Table 7: 5 63 191 forward-left)
  turn_left = 6,       // edge rotation to the left
  turn_right = 7,      // edge rotation to the right
  read_line = 14,      // the robot answers with its 12 line sensors, '0' or '1' each (section 3.1)
  read_distance = 15,  // the robot answers with the distance sensor's reading in cm
  tilt = 35,           // camera inclination, DEGREES 0 .. kMaxTiltDegrees
};

inline constexpr int kMaxCommands = 49;
inline constexpr std::uint8_t kSaveScript = 50;
inline constexpr std::uint8_t kRunScript = 51;
inline constexpr int kMaxTiltDegrees = 135;  // the S3003 servo's range (seed 004, section 3.4)

struct Command {
  Code code = Code::stop;
  std::vector<std::uint8_t> params;
  bool operator==(const Command&) const = default;
};

struct SaveScript {
  std::uint8_t slot = 0;
  std::string code;
  bool operator==(const SaveScript&) const = default;
};

struct RunScript {
  std::uint8_t slot = 0;
  bool operator==(const RunScript&) const = default;
};

using Message = std::variant<std::vector<Command>, SaveScript, RunScript>;

// A message or command that breaks the API: what and where (the byte offset when decoding).
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Table 7's commands.
Command off();
Command forward();                    // 1 191
Command forward_left();               // 5 63 191
Command forward_right();              // 5 191 63
Command turn_left();                  // 6
Command turn_right();                 // 7
Command tilt(int degrees);            // 35 x; ProtocolError outside 0 .. kMaxTiltDegrees
Command motors(int left, int right);  // 5 L R; ProtocolError outside 0 .. 255

// The command of a state machine action (configs/charlie/handsequence.yaml): stop, forward,
// forward_left, forward_right, turn_left, turn_right, and tilt at tilt_degrees. ProtocolError
// for any other action, or a tilt out of range.
Command command_for(std::string_view action, int tilt_degrees = 0);

// The name of a code ("forward"), or nullopt for a code beckon does not know.
std::optional<std::string_view> name(std::uint8_t code);
// How many parameter bytes follow a known code.
int parameter_count(Code code);

// Checks a command (known code, its number of parameters, each within its range) and throws
// ProtocolError naming the command and the value when it is not.
void check(const Command& command);

Bytes encode(std::span<const Command> commands);  // 1 .. kMaxCommands commands, each checked
Bytes encode(const SaveScript& script);           // code of 1 .. 65533 bytes (one WebSocket frame)
Bytes encode(const RunScript& run);
Bytes encode_message(const Message& message);  // any of the three

// The message in a byte string, every command checked; ProtocolError naming the byte offset of
// what is wrong (empty, unknown code, missing parameter, trailing bytes, out of range).
Message decode(std::span<const std::uint8_t> bytes);

// "1 191" or "5 63 191": a command as Table 7 writes it.
std::string to_string(const Command& command);

}  // namespace beckon::charlie
