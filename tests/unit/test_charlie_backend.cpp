// backend.charlie's decisions without a network (plugins/backends/charlie/commander.hpp): each
// action's bytes (Table 7), refusals before the wire, change-only sending, the stale-source stop,
// what happens around a lost connection, scripts, the robot's answers, and the URL parser.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "commander.hpp"
#include "url.hpp"

namespace beckon::charlie_backend {
namespace {

using charlie::Bytes;

constexpr double kTimeout = 0.5;

bool mentions(const std::vector<std::string>& lines, const std::string& part) {
  for (const std::string& l : lines)
    if (l.find(part) != std::string::npos) return true;
  return false;
}

std::vector<Bytes> sent(const Step& step) {
  std::vector<Bytes> out;
  for (const WireMessage& m : step.send) out.push_back(m.bytes);
  return out;
}

// A commander that is connected (so it sends) at t = 0.
Commander connected() {
  Commander c(kTimeout);
  c.on_connected(0);
  return c;
}

TEST(CharlieCommander, EveryActionMapsToTable7Bytes) {
  const std::vector<std::pair<std::string, Bytes>> cases{
      {"forward", {1, 1, 191}},
      {"forward_left", {1, 5, 63, 191}},
      {"forward_right", {1, 5, 191, 63}},
      {"turn_left", {1, 6}},
      {"turn_right", {1, 7}},
      {"read_distance", {1, 15}},
      {"read_line", {1, 14}},
  };
  for (const auto& [action, bytes] : cases) {
    Commander c = connected();
    const Step step = c.on_intent(action, {}, 0.1);
    EXPECT_EQ(sent(step), std::vector<Bytes>{bytes}) << action;
    EXPECT_TRUE(step.warnings.empty()) << action;
  }
  Commander c = connected();
  EXPECT_EQ(sent(c.on_intent("tilt", {{"degrees", "30"}}, 0.1)),
            std::vector<Bytes>{Bytes({1, 35, 30})});
  EXPECT_EQ(sent(c.on_intent("tilt", {{"degrees", " 135 "}}, 0.2)),
            std::vector<Bytes>{Bytes({1, 35, 135})});
  EXPECT_EQ(sent(c.on_intent("tilt", {{"degrees", "0"}}, 0.3)),
            std::vector<Bytes>{Bytes({1, 35, 0})});
  EXPECT_EQ(sent(c.on_intent("run_script", {{"slot", "7"}}, 0.4)),
            std::vector<Bytes>{Bytes({51, 7})});
  const Step save =
      c.on_intent("save_script", {{"slot", "255"}, {"code", "executeCommand(0)\n"}}, 0.5);
  ASSERT_EQ(save.send.size(), 1u);
  EXPECT_EQ(save.send[0].bytes, charlie::encode(charlie::SaveScript{255, "executeCommand(0)\n"}));
  EXPECT_EQ(save.send[0].text, "50 255 + 18 bytes of code");
  // Off and stop are the same OFF, and the log text is Table 7's.
  Commander d = connected();
  const Step fwd = d.on_intent("forward_left", {}, 0.1);
  ASSERT_EQ(fwd.send.size(), 1u);
  EXPECT_EQ(fwd.send[0].text, "5 63 191");
  EXPECT_EQ(sent(d.on_intent("off", {}, 0.2)), std::vector<Bytes>{Bytes({1, 0})});
  EXPECT_FALSE(d.moving());
}

TEST(CharlieCommander, RefusesBadValuesBeforeTheWireNamingActionAndValue) {
  struct Case {
    std::string action;
    SlotMap slots;
    std::string named;  // what the warning must mention
  };
  const std::vector<Case> cases{
      {"tilt", {{"degrees", "200"}}, "200"},
      {"tilt", {{"degrees", "-1"}}, "-1"},
      {"tilt", {{"degrees", "abc"}}, "abc"},
      {"tilt", {{"degrees", "30.5"}}, "30.5"},
      {"tilt", {{"degrees", ""}}, "degrees"},
      {"tilt", {}, "degrees"},
      {"tilt", {{"degrees", "99999999999999"}}, "99999999999999"},
      {"run_script", {{"slot", "256"}}, "256"},
      {"run_script", {{"slot", "x1"}}, "x1"},
      {"save_script", {{"slot", "3"}}, "code"},
      {"save_script", {{"code", "executeCommand(0)"}}, "slot"},
      {"jump", {}, "jump"},
  };
  for (const Case& k : cases) {
    SCOPED_TRACE(k.action + " " + k.named);
    Commander c = connected();
    const Step step = c.on_intent(k.action, k.slots, 0.1);
    EXPECT_TRUE(step.send.empty()) << "a refused command reached the wire";
    ASSERT_EQ(step.warnings.size(), 1u);
    EXPECT_TRUE(mentions(step.warnings, "refusing '" + k.action + "'")) << step.warnings[0];
    EXPECT_TRUE(mentions(step.warnings, k.named)) << step.warnings[0];
  }
}

TEST(CharlieCommander, ARefusedCommandWhileMovingStopsTheRobot) {
  Commander c = connected();
  ASSERT_EQ(c.on_intent("forward", {}, 0.1).send.size(), 1u);
  ASSERT_TRUE(c.moving());
  const Step refused = c.on_intent("tilt", {{"degrees", "200"}}, 0.2);
  EXPECT_EQ(sent(refused), std::vector<Bytes>{Bytes({1, 0})});
  EXPECT_EQ(refused.warnings.size(), 1u);
  EXPECT_FALSE(c.moving());
  // The same refused intent again (its keep-alive) is neither warned again nor sent.
  const Step again = c.on_intent("tilt", {{"degrees", "200"}}, 0.3);
  EXPECT_TRUE(again.send.empty());
  EXPECT_TRUE(again.warnings.empty());
  // A refused command while stopped sends nothing.
  EXPECT_TRUE(c.on_intent("jump", {}, 0.4).send.empty());
}

TEST(CharlieCommander, SendsOnlyWhenTheCommandChanges) {
  Commander c = connected();
  EXPECT_EQ(c.on_intent("forward", {}, 0.1).send.size(), 1u);
  EXPECT_TRUE(c.on_intent("forward", {}, 0.2).send.empty()) << "a keep-alive is no new message";
  EXPECT_TRUE(c.on_intent("forward", {}, 0.3).send.empty());
  EXPECT_EQ(sent(c.on_intent("tilt", {{"degrees", "30"}}, 0.4)),
            std::vector<Bytes>{Bytes({1, 35, 30})});
  EXPECT_TRUE(c.on_intent("tilt", {{"degrees", "30"}}, 0.5).send.empty());
  EXPECT_EQ(sent(c.on_intent("tilt", {{"degrees", "40"}}, 0.6)),
            std::vector<Bytes>{Bytes({1, 35, 40})})
      << "a tilt to a new angle is sent";
  EXPECT_TRUE(c.on_intent("forward", {}, 0.7).send.empty()) << "the robot already drives forward";
  EXPECT_EQ(sent(c.on_intent("turn_left", {}, 0.8)), std::vector<Bytes>{Bytes({1, 6})});
  EXPECT_EQ(sent(c.on_intent("stop", {}, 0.9)), std::vector<Bytes>{Bytes({1, 0})});
  EXPECT_TRUE(c.on_intent("off", {}, 1.0).send.empty()) << "already stopped";
  // Other slots (confidence-like extras) do not make a keep-alive a new command.
  EXPECT_EQ(c.on_intent("turn_right", {{"why", "a"}}, 1.1).send.size(), 1u);
  EXPECT_TRUE(c.on_intent("turn_right", {{"why", "b"}}, 1.2).send.empty());
  // A repeated run_script is a keep-alive too: the script runs once.
  EXPECT_EQ(c.on_intent("run_script", {{"slot", "2"}}, 1.3).send.size(), 1u);
  EXPECT_TRUE(c.on_intent("run_script", {{"slot", "2"}}, 1.4).send.empty());
  EXPECT_EQ(c.on_intent("run_script", {{"slot", "3"}}, 1.5).send.size(), 1u);
}

TEST(CharlieCommander, StopsAMovingRobotWhenTheSourceGoesSilent) {
  Commander c = connected();
  c.on_intent("forward", {}, 1.0);
  c.on_intent("forward", {}, 1.2);  // keep-alives hold it
  c.on_intent("forward", {}, 1.4);
  EXPECT_TRUE(c.on_tick(1.85).send.empty()) << "0.45 s of silence is within the timeout";
  const Step stale = c.on_tick(1.9);
  EXPECT_EQ(sent(stale), std::vector<Bytes>{Bytes({1, 0})});
  EXPECT_TRUE(mentions(stale.notes, "command source silent for 0.500 s")) << stale.notes.at(0);
  EXPECT_FALSE(c.moving());
  EXPECT_TRUE(c.on_tick(5.0).send.empty()) << "OFF once";
  // The source comes back with the same command: the robot is not resumed silently.
  const Step back = c.on_intent("forward", {}, 6.0);
  EXPECT_TRUE(back.send.empty());
  EXPECT_TRUE(mentions(back.notes, "not resuming 'forward'"));
  EXPECT_TRUE(c.on_intent("forward", {}, 6.1).notes.empty()) << "said once";
  // A new command is obeyed.
  EXPECT_EQ(sent(c.on_intent("forward_right", {}, 6.2)),
            std::vector<Bytes>{Bytes({1, 5, 191, 63})});
}

TEST(CharlieCommander, AStoppedRobotOrAStillCameraNeedsNoKeepAlive) {
  Commander c = connected();
  c.on_intent("tilt", {{"degrees", "60"}}, 0.0);
  EXPECT_TRUE(c.on_tick(10.0).send.empty());
  c.on_intent("forward", {}, 10.0);
  c.on_intent("stop", {}, 10.1);
  EXPECT_TRUE(c.on_tick(20.0).send.empty());
}

TEST(CharlieCommander, AScriptMayMoveTheRobotSoItIsStoppedWhenStale) {
  Commander c = connected();
  c.on_intent("run_script", {{"slot", "1"}}, 0.0);
  EXPECT_TRUE(c.moving());
  EXPECT_EQ(sent(c.on_tick(0.6)), std::vector<Bytes>{Bytes({1, 0})});
  // After a script the motion is unknown: stop is sent even if stop was the last motion sent.
  Commander d = connected();
  d.on_intent("run_script", {{"slot", "1"}}, 0.0);
  EXPECT_EQ(sent(d.on_intent("stop", {}, 0.1)), std::vector<Bytes>{Bytes({1, 0})});
}

TEST(CharlieCommander, AfterAReconnectNothingResumesUntilANewCommand) {
  Commander c = connected();
  c.on_intent("forward", {}, 0.1);
  c.on_intent("tilt", {{"degrees", "20"}}, 0.15);
  c.on_intent("forward", {}, 0.2);
  c.on_disconnected();
  EXPECT_FALSE(c.connected());
  EXPECT_FALSE(c.moving());
  EXPECT_TRUE(c.on_tick(5).send.empty()) << "nothing to send on without a connection";
  EXPECT_TRUE(c.on_intent("forward", {}, 0.3).send.empty());
  c.on_connected(1.0);  // the client wrote OFF first
  const Step keep_alive = c.on_intent("forward", {}, 1.1);
  EXPECT_TRUE(keep_alive.send.empty()) << "the command from before the drop is not resumed";
  EXPECT_TRUE(mentions(keep_alive.notes, "after the connection dropped"));
  EXPECT_EQ(sent(c.on_intent("turn_left", {}, 1.2)), std::vector<Bytes>{Bytes({1, 6})});
  EXPECT_EQ(sent(c.on_intent("tilt", {{"degrees", "20"}}, 1.3)),
            std::vector<Bytes>{Bytes({1, 35, 20})})
      << "the camera's angle is unknown after a reconnect";
}

TEST(CharlieCommander, CommandsWhileDisconnectedAreNotSentLater) {
  Commander c(kTimeout);
  const Step early = c.on_intent("forward", {}, 0.1);
  EXPECT_TRUE(early.send.empty());
  EXPECT_TRUE(mentions(early.warnings, "not connected"));
  c.on_connected(0.2);
  EXPECT_TRUE(c.on_intent("forward", {}, 0.3).send.empty());
  EXPECT_EQ(c.on_intent("forward_left", {}, 0.4).send.size(), 1u);
}

TEST(CharlieCommander, ShutdownSendsOffWhenConnected) {
  Commander c = connected();
  c.on_intent("forward", {}, 0.1);
  const Step down = c.on_shutdown();
  EXPECT_EQ(sent(down), std::vector<Bytes>{Bytes({1, 0})});
  EXPECT_FALSE(c.moving());
  Commander never(kTimeout);
  EXPECT_TRUE(never.on_shutdown().send.empty());
}

TEST(CharlieCommander, AnswersAreParsedDefensively) {
  Commander c = connected();
  c.on_intent("read_distance", {}, 0.1);
  c.on_intent("read_line", {}, 0.2);
  const Step distance = c.on_text("37");
  ASSERT_TRUE(distance.answer);
  EXPECT_EQ(distance.answer->first, "read_distance");
  EXPECT_EQ(distance.answer->second, "37");
  const Step line = c.on_text("000011110000");
  ASSERT_TRUE(line.answer);
  EXPECT_EQ(line.answer->first, "read_line");
  // Nothing pending, garbage, binary: warnings, never an answer.
  const Step unsolicited = c.on_text("12");
  EXPECT_FALSE(unsolicited.answer);
  EXPECT_TRUE(mentions(unsolicited.warnings, "no read pending"));
  c.on_intent("read_distance", {}, 0.3);
  const Step garbage = c.on_text(std::string("4\x01\xff", 3));
  EXPECT_FALSE(garbage.answer);
  EXPECT_TRUE(mentions(garbage.warnings,
                       "malformed answer to read_distance: '4?"
                       "?'"));
  c.on_intent("read_line", {}, 0.4);
  EXPECT_FALSE(c.on_text("0101").answer);
  EXPECT_TRUE(mentions(c.on_binary({3, 1}).warnings,
                       "unexpected binary message from the robot, ignored: 3 1"));
  EXPECT_TRUE(mentions(c.on_binary({}).warnings, "empty"));
  // A lost connection forgets the pending reads: an answer after a reconnect is unsolicited.
  c.on_intent("read_distance", {}, 0.5);
  c.on_disconnected();
  c.on_connected(1);
  EXPECT_FALSE(c.on_text("37").answer);
}

TEST(CharlieCommander, DescribesMessagesAsTable7WritesThem) {
  EXPECT_EQ(describe({1, 5, 63, 191}), "5 63 191");
  EXPECT_EQ(describe({2, 35, 40, 0}), "35 40; 0");
  EXPECT_EQ(describe({51, 9}), "51 9");
  EXPECT_EQ(describe({1, 99}), "bytes 1 99");
  EXPECT_EQ(off_message().bytes, (Bytes{1, 0}));
}

TEST(CharlieUrl, ParsesWsUrlsAndRefusesOthers) {
  const WsUrl a = parse_ws_url("ws://127.0.0.1:8765/");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, "8765");
  EXPECT_EQ(a.target, "/");
  const WsUrl b = parse_ws_url("ws://charlie.local");
  EXPECT_EQ(b.host, "charlie.local");
  EXPECT_EQ(b.port, "80");
  EXPECT_EQ(b.target, "/");
  const WsUrl c = parse_ws_url("ws://[::1]:9000/robot?x=1");
  EXPECT_EQ(c.host, "::1");
  EXPECT_EQ(c.port, "9000");
  EXPECT_EQ(c.target, "/robot?x=1");
  for (const char* bad : {"http://x/", "wss://x/", "ws://", "ws://:80/", "ws://x:0/",
                          "ws://x:65536/", "ws://x:ab/", "ws://[::1/", "ws://u@x/", "ws://x/a b"}) {
    try {
      parse_ws_url(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace beckon::charlie_backend
