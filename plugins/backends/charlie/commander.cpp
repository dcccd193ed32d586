#include "commander.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <span>
#include <variant>

namespace beckon::charlie_backend {
namespace {

constexpr std::size_t kShownBytes = 16;  // of a message that is listed byte by byte in a log line
constexpr int kMaxDistanceCm = 100000;   // an answer above this is not a distance sensor's

// Text from the network or the bus made safe for a log line.
std::string shown(std::string_view text, std::size_t max_chars = 80) {
  std::string out;
  for (const char c : text.substr(0, max_chars)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u < 0x20 || u >= 0x7f) ? '?' : c;
  }
  if (text.size() > max_chars) out += "...";
  return out;
}

std::string listed(const charlie::Bytes& bytes) {
  std::string out;
  for (std::size_t i = 0; i < bytes.size() && i < kShownBytes; ++i)
    out += (i ? " " : "") + std::to_string(bytes[i]);
  if (bytes.size() > kShownBytes) out += " ... (" + std::to_string(bytes.size()) + " bytes)";
  return out;
}

std::string_view trimmed(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

// The integer in slot `key` within lo .. hi; ProtocolError naming the slot and the value.
int integer_slot(const SlotMap& slots, std::string_view key, int lo, int hi) {
  const auto it = slots.find(key);
  if (it == slots.end()) throw charlie::ProtocolError("slot '" + std::string(key) + "' is missing");
  const std::string_view text = trimmed(it->second);
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || end != text.data() + text.size() || ec == std::errc::invalid_argument)
    throw charlie::ProtocolError(std::string(key) + " '" + shown(it->second, 40) +
                                 "' is not an integer");
  if (ec == std::errc::result_out_of_range || value < lo || value > hi)
    throw charlie::ProtocolError(std::string(key) + " " + shown(text, 40) + " is outside " +
                                 std::to_string(lo) + " .. " + std::to_string(hi));
  return value;
}

// The intent as a comparable key: its action and the values of the slots it uses, so a
// republished intent (a keep-alive) is recognised whatever else it carries.
std::string key_of(std::string_view action, const SlotMap& slots) {
  std::string key(action);
  for (const char* slot : {"degrees", "slot", "code"})
    if (const auto it = slots.find(std::string_view(slot)); it != slots.end())
      key += std::string("\x1f") + slot + "=" + it->second;
  return key;
}

bool is_drive(std::string_view action) {
  return action == "forward" || action == "forward_left" || action == "forward_right" ||
         action == "turn_left" || action == "turn_right";
}

}  // namespace

WireMessage off_message() {
  const charlie::Command off = charlie::off();
  return {charlie::encode(std::span(&off, 1)), charlie::to_string(off)};
}

std::string describe(const charlie::Bytes& bytes) {
  try {
    const charlie::Message message = charlie::decode(bytes);
    if (const auto* commands = std::get_if<std::vector<charlie::Command>>(&message)) {
      std::string out;
      for (const charlie::Command& c : *commands)
        out += (out.empty() ? "" : "; ") + charlie::to_string(c);
      return out;
    }
    if (const auto* run = std::get_if<charlie::RunScript>(&message))
      return std::to_string(charlie::kRunScript) + " " + std::to_string(run->slot);
    const auto& save = std::get<charlie::SaveScript>(message);
    return std::to_string(charlie::kSaveScript) + " " + std::to_string(save.slot) + " + " +
           std::to_string(save.code.size()) + " bytes of code";
  } catch (const charlie::ProtocolError&) {
    return "bytes " + listed(bytes);
  }
}

Commander::Commander(double command_timeout_s) : command_timeout_s_(command_timeout_s) {}

Commander::Mapped Commander::map(std::string_view action, const SlotMap& slots) const {
  using Kind = Mapped::Kind;
  const auto one = [](const charlie::Command& c) { return charlie::encode(std::span(&c, 1)); };
  if (action == "stop" || action == "off" || is_drive(action)) {
    const charlie::Command c = charlie::command_for(action == "off" ? "stop" : action);
    return {Kind::motion, one(c), c};
  }
  if (action == "tilt") {
    const charlie::Command c =
        charlie::tilt(integer_slot(slots, "degrees", 0, charlie::kMaxTiltDegrees));
    return {Kind::tilt, one(c), c};
  }
  if (action == "read_distance" || action == "read_line") {
    const charlie::Command c{
        action == "read_line" ? charlie::Code::read_line : charlie::Code::read_distance, {}};
    return {Kind::read, one(c), c};
  }
  if (action == "run_script") {
    const auto slot = static_cast<std::uint8_t>(integer_slot(slots, "slot", 0, 255));
    return {Kind::run_script, charlie::encode(charlie::RunScript{slot}), std::nullopt};
  }
  if (action == "save_script") {
    const auto slot = static_cast<std::uint8_t>(integer_slot(slots, "slot", 0, 255));
    const auto code = slots.find(std::string_view("code"));
    if (code == slots.end() || code->second.empty())
      throw charlie::ProtocolError("slot 'code' is missing or empty");
    return {Kind::save_script, charlie::encode(charlie::SaveScript{slot, code->second}),
            std::nullopt};
  }
  throw charlie::ProtocolError(
      "unknown action (stop, off, forward, forward_left, forward_right, turn_left, turn_right, "
      "tilt, "
      "run_script, save_script, read_distance, read_line)");
}

void Commander::send(Step& step, charlie::Bytes bytes) {
  std::string text = describe(bytes);
  step.send.push_back({std::move(bytes), std::move(text)});
}

void Commander::stop_moving(Step& step, const std::string& why) {
  WireMessage off = off_message();
  step.notes.push_back(why + ": sending " + off.text + " (OFF)");
  step.send.push_back(std::move(off));
  last_motion_ = charlie::off();
  motion_ = Motion::stopped;
}

Step Commander::on_intent(std::string_view action, const SlotMap& slots, double now_s) {
  Step step;
  const std::string key = key_of(action, slots);
  const bool moves = is_drive(action) || action == "run_script";
  if (key == last_key_) {  // a keep-alive: the source still means what it said
    if (!last_key_valid_) return step;
    last_command_s_ = now_s;
    if (moves && !moving() && !stopped_by_.empty() && !hold_noted_) {
      step.notes.push_back("not resuming '" + shown(action) + "' after " + stopped_by_ +
                           ": waiting for a new command");
      hold_noted_ = true;
    }
    return step;
  }
  last_key_ = key;
  Mapped mapped;
  try {
    mapped = map(action, slots);
  } catch (const charlie::ProtocolError& e) {
    last_key_valid_ = false;
    step.warnings.push_back("refusing '" + shown(action) + "': " + e.what());
    if (connected_ && moving()) stop_moving(step, "refused command while moving");
    return step;
  }
  last_key_valid_ = true;
  last_command_s_ = now_s;
  stopped_by_.clear();
  hold_noted_ = false;
  if (!connected_) {
    step.warnings.push_back(
        "not connected: '" + shown(action) +
        "' is not sent, nor later (the robot is stopped; give a new command once connected)");
    return step;
  }
  using Kind = Mapped::Kind;
  switch (mapped.kind) {
    case Kind::motion:
      if (last_motion_ != mapped.command) {
        send(step, std::move(mapped.bytes));
        last_motion_ = mapped.command;
        motion_ = mapped.command->code == charlie::Code::stop ? Motion::stopped : Motion::driving;
      }
      break;
    case Kind::tilt:
      if (tilt_ != mapped.command->params.at(0)) {
        send(step, std::move(mapped.bytes));
        tilt_ = mapped.command->params.at(0);
      }
      break;
    case Kind::read:
      send(step, std::move(mapped.bytes));
      pending_reads_.push_back(mapped.command->code);
      break;
    case Kind::save_script:
      send(step, std::move(mapped.bytes));
      break;
    case Kind::run_script:
      send(step, std::move(mapped.bytes));
      motion_ = Motion::script;  // a script may drive the robot: what it leaves running is unknown
      last_motion_.reset();
      break;
  }
  return step;
}

Step Commander::on_tick(double now_s) {
  Step step;
  if (connected_ && moving() && now_s - last_command_s_ >= command_timeout_s_) {
    char silent[32];
    std::snprintf(silent, sizeof silent, "%.3f", now_s - last_command_s_);
    stop_moving(step, std::string("command source silent for ") + silent + " s");
    stopped_by_ = "the command source went silent";
    hold_noted_ = false;
  }
  return step;
}

void Commander::on_connected(double now_s) {
  connected_ = true;
  motion_ = Motion::stopped;  // the client sent OFF before anything else
  last_motion_ = charlie::off();
  tilt_.reset();
  pending_reads_.clear();
  last_command_s_ = now_s;
  hold_noted_ = false;  // a keep-alive of the command from before the drop is noted once more
}

void Commander::on_disconnected() {
  if (connected_ && moving()) {
    stopped_by_ = "the connection dropped";
    hold_noted_ = false;
  }
  connected_ = false;
  motion_ = Motion::stopped;  // the robot stops when its client goes; OFF is sent on reconnecting
  last_motion_.reset();
  tilt_.reset();
  pending_reads_.clear();
}

Step Commander::on_shutdown() {
  Step step;
  if (connected_) {
    WireMessage off = off_message();
    step.notes.push_back("shutting down: sending " + off.text + " (OFF)");
    step.send.push_back(std::move(off));
  }
  motion_ = Motion::stopped;
  last_motion_ = charlie::off();
  return step;
}

Step Commander::on_text(std::string_view text) {
  Step step;
  if (pending_reads_.empty()) {
    step.warnings.push_back("unexpected text from the robot (no read pending): '" + shown(text) +
                            "'");
    return step;
  }
  const charlie::Code code = pending_reads_.front();
  pending_reads_.pop_front();
  const std::string name(charlie::name(static_cast<std::uint8_t>(code)).value_or("read"));
  bool ok = false;
  if (code == charlie::Code::read_line) {
    ok = text.size() == 12 &&
         std::all_of(text.begin(), text.end(), [](char c) { return c == '0' || c == '1'; });
  } else {
    int cm = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), cm);
    ok = !text.empty() && ec == std::errc() && end == text.data() + text.size() && cm >= -1 &&
         cm <= kMaxDistanceCm;
  }
  if (!ok) {
    step.warnings.push_back("malformed answer to " + name + ": '" + shown(text) + "'");
    return step;
  }
  step.answer = std::make_pair(name, std::string(text));
  step.notes.push_back(
      name + " answered " + std::string(text) +
      (code == charlie::Code::read_distance ? (text == "-1" ? " (out of range)" : " cm") : ""));
  return step;
}

Step Commander::on_binary(const charlie::Bytes& bytes) {
  Step step;
  step.warnings.push_back("unexpected binary message from the robot, ignored: " +
                          (bytes.empty() ? std::string("empty") : listed(bytes)));
  return step;
}

}  // namespace beckon::charlie_backend
