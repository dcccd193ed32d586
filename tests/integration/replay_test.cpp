// The replay clock: the same config and inputs give the same bus traffic, byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

constexpr int kDomainReplay = domain::kReplay;
constexpr int kDomainReplayOther = domain::kReplayOther;

TEST(Replay, DemoBusLogIsByteIdentical) {
  TempDir dir;
  const std::string demo = demo_copy(dir, kDomainReplay);
  std::vector<std::string> logs, outs;
  for (const char* name : {"a.jsonl", "b.jsonl"}) {
    const fs::path log = dir / name;
    // One run at a time: both on the same domain, neither hears the other.
    const RunResult r = beckon({"run", demo, "--clock", "replay", "--bus-log", log.string()}, dir, 90);
    ASSERT_FALSE(r.timed_out) << r.description;
    ASSERT_EQ(r.exit.code, 0) << r.description;
    logs.push_back(read_file(log));
    outs.push_back(r.out);
  }
  ASSERT_FALSE(logs[0].empty()) << "the bus log is empty";
  EXPECT_TRUE(logs[0] == logs[1]) << "two replay runs wrote different bus logs (kept in " << dir.path() << ")";
  EXPECT_EQ(outs[0], outs[1]) << "two replay runs logged differently";

  // What is in it: every line is {t, topic, data}; utterances, intents and odometry all appear,
  // time never goes back, and the robot moved.
  std::map<std::string, int> per_topic;
  std::set<std::string> actions;
  long long last_t = -1;
  double max_distance = 0;
  const std::vector<Json> entries = json_lines(logs[0]);
  EXPECT_EQ(entries.size(), lines(logs[0]).size()) << "some bus log lines are not JSON";
  for (const Json& e : entries) {
    ASSERT_TRUE(e.is_object() && json::find(e, "t") && json::find(e, "t")->is_number_integer() && string_at(e, "topic") && json::find(e, "data"))
        << json::dump(e);
    const long long t = json::to_int(*json::find(e, "t"));
    EXPECT_GE(t, last_t) << json::dump(e);
    last_t = t;
    const std::string topic = *string_at(e, "topic");
    ++per_topic[topic];
    const Json& data = *json::find(e, "data");
    if (topic == "beckon/intent") actions.insert(string_at(data, "action").value_or("?"));
    if (topic == "beckon/odom")
      max_distance = std::max(max_distance, std::hypot(number_at(data, "x").value_or(0), number_at(data, "y").value_or(0)));
  }
  EXPECT_GT(per_topic["beckon/utterance"], 0) << logs[0].substr(0, 2000);
  EXPECT_GT(per_topic["beckon/intent"], 0) << logs[0].substr(0, 2000);
  EXPECT_GT(per_topic["beckon/odom"], 10) << logs[0].substr(0, 2000);
  EXPECT_GT(per_topic["rt/odom"], 10) << logs[0].substr(0, 2000);
  EXPECT_EQ(per_topic["beckon/odom"], per_topic["rt/odom"]) << "both odometry topics are published together";
  EXPECT_TRUE(actions.count("forward")) << "the demo commands include a forward motion";
  EXPECT_GT(actions.size(), 1u) << "the demo commands more than one kind of motion";
  EXPECT_GT(max_distance, 0.1) << "the robot never moved";
}

// A different input gives a different log: the comparison above can fail.
TEST(Replay, DifferentCommandsGiveDifferentLog) {
  TempDir dir;
  const std::string demo = demo_copy(dir, kDomainReplayOther);
  const fs::path other = dir.write("other-commands.txt", "turn left\n");
  const fs::path a = dir / "a.jsonl", b = dir / "b.jsonl";
  const RunResult ra = beckon({"run", demo, "--clock", "replay", "--bus-log", a.string()}, dir, 90);
  ASSERT_EQ(ra.exit.code, 0) << ra.description;
  const RunResult rb = beckon({"run", demo, "--clock", "replay", "--bus-log", b.string(), "--set",
                               "console.file=" + other.string()},
                              dir, 90);
  ASSERT_EQ(rb.exit.code, 0) << rb.description;
  EXPECT_NE(read_file(a), read_file(b));
  EXPECT_TRUE(contains(read_file(b), "\"action\":\"left\"")) << read_file(b).substr(0, 2000);
}

}  // namespace
}  // namespace beckon::itest
