// Charlie's byte API (lib/charlie): Table 7 of seed 004 byte for byte, scripts, and every way a
// message can be malformed or out of range refused with the byte or value named.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "beckon/charlie/protocol.hpp"
#include "beckon/charlie/robot.hpp"
#include "beckon/files/files.hpp"

namespace beckon::charlie {
namespace {

Bytes one(const Command& c) { return encode(std::vector{c}); }

std::string decode_error(const Bytes& bytes) {
  try {
    decode(bytes);
  } catch (const ProtocolError& e) {
    return e.what();
  }
  return "";
}

// Seed 004, Table 7: each state's command as the robot receives it (count byte first).
TEST(CharlieProtocol, Table7CommandsByteForByte) {
  EXPECT_EQ(one(off()), (Bytes{1, 0}));
  EXPECT_EQ(one(forward()), (Bytes{1, 1, 191}));
  EXPECT_EQ(one(forward_left()), (Bytes{1, 5, 63, 191}));
  EXPECT_EQ(one(forward_right()), (Bytes{1, 5, 191, 63}));
  EXPECT_EQ(one(turn_left()), (Bytes{1, 6}));
  EXPECT_EQ(one(turn_right()), (Bytes{1, 7}));
  EXPECT_EQ(one(tilt(0)), (Bytes{1, 35, 0}));
  EXPECT_EQ(one(tilt(135)), (Bytes{1, 35, 135}));
  EXPECT_EQ(to_string(forward_left()), "5 63 191");
  EXPECT_EQ(to_string(off()), "0");
}

TEST(CharlieProtocol, SeveralCommandsInOneMessageAndBack) {
  const std::vector<Command> commands{tilt(40), forward(), off()};
  const Bytes bytes = encode(commands);
  EXPECT_EQ(bytes, (Bytes{3, 35, 40, 1, 191, 0}));
  EXPECT_EQ(std::get<std::vector<Command>>(decode(bytes)), commands);
}

// Section 3.1: save a script with 50, its slot and its code; run it with 51 and the slot.
TEST(CharlieProtocol, ScriptsSaveAndRunBySlot) {
  const SaveScript save{200, "while True:\n  executeCommand(0)\n"};
  const Bytes bytes = encode(save);
  ASSERT_GE(bytes.size(), 3u);
  EXPECT_EQ(bytes[0], 50);
  EXPECT_EQ(bytes[1], 200);
  EXPECT_EQ(std::string(bytes.begin() + 2, bytes.end()), save.code);
  EXPECT_EQ(std::get<SaveScript>(decode(bytes)), save);
  EXPECT_EQ(encode(RunScript{7}), (Bytes{51, 7}));
  EXPECT_EQ(std::get<RunScript>(decode(Bytes{51, 255})).slot, 255);
  EXPECT_THROW(encode(SaveScript{1, ""}), ProtocolError);
}

// Out-of-range values never reach the wire: the encoder refuses them, naming the value.
TEST(CharlieProtocol, OutOfRangeValuesAreRefusedBeforeTheWire) {
  EXPECT_THROW(tilt(136), ProtocolError);
  EXPECT_THROW(tilt(-1), ProtocolError);
  EXPECT_THROW(motors(256, 0), ProtocolError);
  try {
    tilt(200);
    FAIL() << "tilt 200 was accepted";
  } catch (const ProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find("200"), std::string::npos) << e.what();
  }
  EXPECT_THROW(one(Command{Code::tilt, {136}}), ProtocolError);
  EXPECT_THROW(one(Command{Code::forward, {}}), ProtocolError) << "forward without its speed";
  EXPECT_THROW(one(Command{Code::stop, {1}}), ProtocolError) << "stop with a parameter";
  EXPECT_THROW(one(Command{static_cast<Code>(99), {}}), ProtocolError) << "an unknown code";
  EXPECT_THROW(encode(std::vector<Command>{}), ProtocolError);
  EXPECT_THROW(encode(std::vector<Command>(kMaxCommands + 1, off())), ProtocolError);
  EXPECT_NO_THROW(encode(std::vector<Command>(kMaxCommands, off())));
}

// What a robot-side reader must refuse: each error names the byte where it is.
TEST(CharlieProtocol, MalformedBytesNameTheirOffset) {
  struct Case {
    Bytes bytes;
    std::string expected;
  };
  const std::vector<Case> cases{
      {{}, "byte 0: empty message"},
      {{0}, "byte 0: the command count is 0"},
      {{52, 0}, "byte 0: the command count is 52"},
      {{1}, "byte 1: command 1 of 1 is missing"},
      {{2, 0}, "byte 2: command 2 of 2 is missing"},
      {{1, 99}, "byte 1: unknown command code 99"},
      {{1, 1}, "byte 2: forward needs 1 parameter byte(s)"},
      {{1, 5, 10}, "byte 3: motors needs 2 parameter byte(s)"},
      {{1, 35, 200}, "byte 1: tilt: 200 is outside 0 .. 135"},
      {{1, 0, 0}, "byte 2: 1 byte(s) after the last command"},
      {{50}, "byte 1: the script slot is missing"},
      {{50, 3}, "byte 2: save script 3 has no code"},
      {{51}, "byte 1: the script slot is missing"},
      {{51, 1, 2}, "byte 2: run script takes one slot byte"},
  };
  for (const Case& c : cases) {
    const std::string error = decode_error(c.bytes);
    EXPECT_EQ(error.rfind(c.expected, 0), 0u)
        << "got '" << error << "', expected it to begin '" << c.expected << "'";
  }
}

// Every byte string of one or two bytes, and every three-byte one that begins like a message
// (count 1 to 3, 50, 51), either decodes to a message that encodes back to the same bytes or is
// refused with a ProtocolError: nothing else happens.
TEST(CharlieProtocol, EveryShortByteStringRoundTripsOrIsRefused) {
  int accepted = 0, refused = 0;
  const auto probe = [&](const Bytes& bytes) {
    try {
      const Message m = decode(bytes);
      EXPECT_EQ(encode_message(m), bytes);
      ++accepted;
    } catch (const ProtocolError&) {
      ++refused;
    }
  };
  for (int a = 0; a < 256; ++a) {
    probe({static_cast<std::uint8_t>(a)});
    for (int b = 0; b < 256; ++b)
      probe({static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b)});
  }
  for (const int first : {1, 2, 3, 50, 51})
    for (int b = 0; b < 256; ++b)
      for (int c = 0; c < 256; ++c)
        probe({static_cast<std::uint8_t>(first), static_cast<std::uint8_t>(b),
               static_cast<std::uint8_t>(c)});
  EXPECT_GT(accepted, 256 * 256) << "every 3-byte script save, at least";
  EXPECT_GT(refused, 0);
}

// The state machine's actions (configs/charlie/handsequence.yaml) as Table 7's commands.
TEST(CharlieProtocol, EachMachineActionIsItsTable7Command) {
  EXPECT_EQ(command_for("stop"), off());
  EXPECT_EQ(command_for("forward"), forward());
  EXPECT_EQ(command_for("forward_left"), forward_left());
  EXPECT_EQ(command_for("forward_right"), forward_right());
  EXPECT_EQ(command_for("turn_left"), turn_left());
  EXPECT_EQ(command_for("turn_right"), turn_right());
  EXPECT_EQ(command_for("tilt", 90), tilt(90));
  EXPECT_THROW(command_for("tilt", 150), ProtocolError);
  EXPECT_THROW(command_for("dance"), ProtocolError);
}

TEST(CharlieProtocol, NamesOfCodes) {
  EXPECT_EQ(name(1), "forward");
  EXPECT_EQ(name(35), "tilt");
  EXPECT_FALSE(name(99).has_value());
  EXPECT_EQ(parameter_count(Code::motors), 2);
}

// Table 7 on the simulated robot: motor bytes are fractions of the top wheel speed.
TEST(CharlieRobot, Table7DrivesTheWheels) {
  const RobotSpec spec;
  Robot robot(spec);
  robot.apply(forward());
  EXPECT_NEAR(robot.left_wheel_m_s(), 0.75 * spec.top_wheel_speed_m_s, 0.002);  // 191/255
  EXPECT_NEAR(robot.right_wheel_m_s(), 0.75 * spec.top_wheel_speed_m_s, 0.002);
  EXPECT_DOUBLE_EQ(robot.angular_rad_s(), 0);
  robot.apply(forward_left());
  EXPECT_NEAR(robot.left_wheel_m_s(), 0.25 * spec.top_wheel_speed_m_s, 0.002);  // 63/255
  EXPECT_GT(robot.angular_rad_s(), 0) << "left motor slower: the robot curves left";
  EXPECT_GT(robot.linear_m_s(), 0);
  robot.apply(forward_right());
  EXPECT_LT(robot.angular_rad_s(), 0);
  robot.apply(turn_left());
  EXPECT_DOUBLE_EQ(robot.linear_m_s(), 0) << "edge rotation turns on the spot";
  EXPECT_GT(robot.angular_rad_s(), 0);
  robot.apply(turn_right());
  EXPECT_LT(robot.angular_rad_s(), 0);
  robot.apply(off());
  EXPECT_FALSE(robot.moving());
  robot.apply(tilt(120));
  EXPECT_EQ(robot.tilt_degrees(), 120);
  EXPECT_THROW(robot.apply(Command{Code::tilt, {140}}), ProtocolError)
      << "beyond the servo's 135 degrees";
  EXPECT_EQ(robot.tilt_degrees(), 120);
}

TEST(CharlieRobot, MovesOnItsWheelsKinematics) {
  Robot robot;
  robot.apply(motors(255, 255));
  for (int i = 0; i < 100; ++i) robot.step(0.01);
  EXPECT_NEAR(robot.pose().x, RobotSpec{}.top_wheel_speed_m_s, 1e-9);
  EXPECT_NEAR(robot.pose().y, 0, 1e-9);
  robot.apply(turn_left());
  const double quarter_s = (M_PI / 2) / robot.angular_rad_s();
  robot.step(quarter_s);
  EXPECT_NEAR(robot.pose().yaw, M_PI / 2, 1e-9);
  EXPECT_NEAR(robot.pose().x, RobotSpec{}.top_wheel_speed_m_s, 1e-9) << "on the spot";
  robot.apply(forward_left());  // an arc: the exact solution ends on the circle of radius v / w
  const double v = robot.linear_m_s(), w = robot.angular_rad_s();
  const geometry::Pose2D start = robot.pose();
  robot.step(M_PI / w);  // half a circle: back the other way, 2 v / w to the side
  EXPECT_NEAR(std::remainder(robot.pose().yaw - start.yaw - M_PI, 2 * M_PI), 0, 1e-9)
      << "heading turned by half a turn";
  EXPECT_NEAR(std::hypot(robot.pose().x - start.x, robot.pose().y - start.y), 2 * v / w, 1e-9);
}

TEST(CharlieRobot, TheDistanceSensorSeesTheNearestWallAhead) {
  Robot robot;
  robot.walls = {{2, -1, 2, 1}, {3, -1, 3, 1}, {-1, -1, -1, 1}};
  EXPECT_NEAR(robot.distance_ahead().value(), 2.0, 1e-12);
  EXPECT_EQ(robot.apply(Command{Code::read_distance, {}}), "200");
  robot.walls = {{5, -1, 5, 1}};
  EXPECT_FALSE(robot.distance_ahead()) << "beyond the SR04's 4 m";
  EXPECT_EQ(robot.apply(Command{Code::read_distance, {}}), "-1");
  robot.line_sensors = "100000000000";
  EXPECT_EQ(robot.apply(Command{Code::read_line, {}}), "100000000000");
}

TEST(CharlieRobot, ScriptSlotsAreFilesReplacedWhole) {
  files::TempDir dir;
  const ScriptStore store(dir.path() / "scripts");
  EXPECT_FALSE(store.load(3));
  store.save({3, "executeCommand(1, 191)\n"});
  store.save({255, "executeCommand(0)\n"});
  EXPECT_EQ(store.load(3), "executeCommand(1, 191)\n");
  store.save({3, "executeCommand(6)\n"});
  EXPECT_EQ(store.load(3), "executeCommand(6)\n");
  EXPECT_EQ(store.file(3).filename(), "slot-003.py");
  std::size_t files_in_folder = 0;
  for ([[maybe_unused]] const auto& entry :
       std::filesystem::directory_iterator(dir.path() / "scripts"))
    ++files_in_folder;
  EXPECT_EQ(files_in_folder, 2u) << "no partial file left behind";
}

TEST(CharlieRobot, ScriptsRunTheirExecuteCommandLines) {
  EXPECT_EQ(script_commands("# forward, then tilt\nexecuteCommand(1, 191)\n\n  "
                            "executeCommand(35,90)\nexecuteCommand(0)\n"),
            (std::vector<Command>{forward(), tilt(90), off()}));
  const auto error = [](const std::string& code) {
    try {
      script_commands(code);
    } catch (const ProtocolError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("executeCommand(0)\nwhile True:\n").rfind("script line 2:", 0), 0u);
  EXPECT_NE(error("executeCommand(35, 200)").find("outside 0 .. 135"), std::string::npos);
  EXPECT_NE(error("executeCommand(5, speedLeft, 3)").find("'speedLeft' is not a byte"),
            std::string::npos);
  EXPECT_NE(error("executeCommand(99)").find("unknown command"), std::string::npos);
}

}  // namespace
}  // namespace beckon::charlie
