#include "beckon/charlie/protocol.hpp"

#include <array>

namespace beckon::charlie {
namespace {

constexpr std::size_t kMaxScriptBytes = 64 * 1024;  // a script is a short program, not a file store

struct CodeInfo {
  Code code;
  std::string_view name;
  int parameters;
  int max_value;  // of each parameter
};

constexpr std::array kCodes{
    CodeInfo{Code::stop, "stop", 0, 0},
    CodeInfo{Code::forward, "forward", 1, 255},
    CodeInfo{Code::motors, "motors", 2, 255},
    CodeInfo{Code::turn_left, "turn_left", 0, 0},
    CodeInfo{Code::turn_right, "turn_right", 0, 0},
    CodeInfo{Code::read_line, "read_line", 0, 0},
    CodeInfo{Code::read_distance, "read_distance", 0, 0},
    CodeInfo{Code::tilt, "tilt", 1, kMaxTiltDegrees},
};

const CodeInfo* find(std::uint8_t code) {
  for (const CodeInfo& info : kCodes)
    if (static_cast<std::uint8_t>(info.code) == code) return &info;
  return nullptr;
}

int checked_byte(int value, int max, const char* what) {
  if (value < 0 || value > max)
    throw ProtocolError(std::string(what) + " " + std::to_string(value) + " is outside 0 .. " +
                        std::to_string(max));
  return value;
}

}  // namespace

Command off() { return {Code::stop, {}}; }
Command forward() { return {Code::forward, {191}}; }
Command forward_left() { return motors(63, 191); }
Command forward_right() { return motors(191, 63); }
Command turn_left() { return {Code::turn_left, {}}; }
Command turn_right() { return {Code::turn_right, {}}; }
Command tilt(int degrees) {
  return {
      Code::tilt,
      {static_cast<std::uint8_t>(checked_byte(degrees, kMaxTiltDegrees, "camera tilt (degrees)"))}};
}
Command motors(int left, int right) {
  return {Code::motors,
          {static_cast<std::uint8_t>(checked_byte(left, 255, "left motor")),
           static_cast<std::uint8_t>(checked_byte(right, 255, "right motor"))}};
}

Command command_for(std::string_view action, int tilt_degrees) {
  if (action == "stop") return off();
  if (action == "forward") return forward();
  if (action == "forward_left") return forward_left();
  if (action == "forward_right") return forward_right();
  if (action == "turn_left") return turn_left();
  if (action == "turn_right") return turn_right();
  if (action == "tilt") return tilt(tilt_degrees);
  throw ProtocolError(
      "no Charlie command for the action '" + std::string(action) +
      "' (stop, forward, forward_left, forward_right, turn_left, turn_right, tilt)");
}

std::optional<std::string_view> name(std::uint8_t code) {
  const CodeInfo* info = find(code);
  return info ? std::optional(info->name) : std::nullopt;
}

int parameter_count(Code code) {
  const CodeInfo* info = find(static_cast<std::uint8_t>(code));
  if (!info) throw ProtocolError("unknown command code " + std::to_string(static_cast<int>(code)));
  return info->parameters;
}

void check(const Command& command) {
  const CodeInfo* info = find(static_cast<std::uint8_t>(command.code));
  if (!info)
    throw ProtocolError("unknown command code " + std::to_string(static_cast<int>(command.code)));
  if (static_cast<int>(command.params.size()) != info->parameters)
    throw ProtocolError(std::string(info->name) + " takes " + std::to_string(info->parameters) +
                        " parameter(s), not " + std::to_string(command.params.size()));
  for (const std::uint8_t p : command.params)
    if (p > info->max_value)
      throw ProtocolError(std::string(info->name) + ": " + std::to_string(p) + " is outside 0 .. " +
                          std::to_string(info->max_value));
}

Bytes encode(std::span<const Command> commands) {
  if (commands.empty() || commands.size() > kMaxCommands)
    throw ProtocolError("a message carries 1 to " + std::to_string(kMaxCommands) +
                        " commands, not " + std::to_string(commands.size()));
  // Built by push_back from a reserved vector: GCC 12 warns (array-bounds, falsely) when a
  // vector made from an initializer list grows by insert.
  Bytes out;
  out.reserve(1 + 3 * commands.size());
  out.push_back(static_cast<std::uint8_t>(commands.size()));
  for (const Command& c : commands) {
    check(c);
    out.push_back(static_cast<std::uint8_t>(c.code));
    out.insert(out.end(), c.params.begin(), c.params.end());
  }
  return out;
}

Bytes encode(const SaveScript& script) {
  if (script.code.empty() || script.code.size() > kMaxScriptBytes)
    throw ProtocolError("script " + std::to_string(script.slot) + ": its code has " +
                        std::to_string(script.code.size()) + " bytes, not 1 to " +
                        std::to_string(kMaxScriptBytes));
  Bytes out;
  out.reserve(2 + script.code.size());
  out.push_back(kSaveScript);
  out.push_back(script.slot);
  out.insert(out.end(), script.code.begin(), script.code.end());
  return out;
}

Bytes encode(const RunScript& run) { return {kRunScript, run.slot}; }

Bytes encode_message(const Message& message) {
  return std::visit(
      [](const auto& m) {
        if constexpr (std::is_same_v<std::decay_t<decltype(m)>, std::vector<Command>>)
          return encode(std::span<const Command>(m));
        else
          return encode(m);
      },
      message);
}

Message decode(std::span<const std::uint8_t> bytes) {
  const auto at = [](std::size_t offset, const std::string& what) {
    return ProtocolError("byte " + std::to_string(offset) + ": " + what);
  };
  if (bytes.empty()) throw at(0, "empty message");
  const std::uint8_t first = bytes[0];
  if (first == kSaveScript || first == kRunScript) {
    if (bytes.size() < 2) throw at(1, "the script slot is missing");
    if (first == kRunScript) {
      if (bytes.size() != 2)
        throw at(2, "run script takes one slot byte; " + std::to_string(bytes.size() - 2) +
                        " more follow");
      return RunScript{bytes[1]};
    }
    if (bytes.size() == 2) throw at(2, "save script " + std::to_string(bytes[1]) + " has no code");
    if (bytes.size() - 2 > kMaxScriptBytes)
      throw at(2, "the script is longer than " + std::to_string(kMaxScriptBytes) + " bytes");
    return SaveScript{bytes[1], std::string(bytes.begin() + 2, bytes.end())};
  }
  if (first == 0 || first > kMaxCommands)
    throw at(0, "the command count is " + std::to_string(first) + ", not 1 to " +
                    std::to_string(kMaxCommands) + " (or 50, 51)");
  std::vector<Command> commands;
  std::size_t i = 1;
  for (int n = 0; n < first; ++n) {
    if (i >= bytes.size())
      throw at(i,
               "command " + std::to_string(n + 1) + " of " + std::to_string(first) + " is missing");
    const CodeInfo* info = find(bytes[i]);
    if (!info) throw at(i, "unknown command code " + std::to_string(bytes[i]));
    if (i + 1 + static_cast<std::size_t>(info->parameters) > bytes.size())
      throw at(bytes.size(), std::string(info->name) + " needs " +
                                 std::to_string(info->parameters) + " parameter byte(s)");
    Command c{info->code,
              Bytes(bytes.begin() + static_cast<std::ptrdiff_t>(i + 1),
                    bytes.begin() + static_cast<std::ptrdiff_t>(i + 1 + info->parameters))};
    try {
      check(c);
    } catch (const ProtocolError& e) {
      throw at(i, e.what());
    }
    commands.push_back(std::move(c));
    i += 1 + static_cast<std::size_t>(info->parameters);
  }
  if (i != bytes.size())
    throw at(i, std::to_string(bytes.size() - i) + " byte(s) after the last command");
  return commands;
}

std::string to_string(const Command& command) {
  std::string out = std::to_string(static_cast<int>(command.code));
  for (const std::uint8_t p : command.params) out += " " + std::to_string(p);
  return out;
}

}  // namespace beckon::charlie
