// Point clouds through the CLI: cloud.file publishes PCD files, `beckon record` writes them (the
// bytes as base64), and `beckon play` and replay.file give back the same bytes; a recording made
// before base64 (bytes as arrays of numbers) still plays.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

constexpr int kDomainCloudRecord = 187;  // see support/beckon_env.hpp for the others
constexpr int kDomainCloudPlay = 188;
constexpr const char* kCloudType = "sensor_msgs::msg::dds_::PointCloud2_";

std::string base64(const std::string& bytes) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  const auto byte = [&](std::size_t k) {
    return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[k]));
  };
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = byte(i) << 16 | byte(i + 1) << 8 | byte(i + 2);
    for (int s = 18; s >= 0; s -= 6) out += abc[(v >> s) & 63];
  }
  if (bytes.size() - i == 1) {
    const std::uint32_t v = byte(i) << 16;
    out += std::string{abc[v >> 18], abc[(v >> 12) & 63], '=', '='};
  } else if (bytes.size() - i == 2) {
    const std::uint32_t v = byte(i) << 16 | byte(i + 1) << 8;
    out += std::string{abc[v >> 18], abc[(v >> 12) & 63], abc[(v >> 6) & 63], '='};
  }
  return out;
}

struct TestCloud {
  std::string pcd;  // a binary PCD file of x, y, z float32
  std::string
      wire;  // the PointCloud2 data cloud.file sends for it: x, y, z and 4 zero bytes a point
};

// A 32 x 24 organised cloud (file k), NaN at every fifth point.
TestCloud make_cloud(int k) {
  constexpr int kW = 32, kH = 24;
  TestCloud c;
  c.pcd =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F "
      "F\n"
      "COUNT 1 1 1\nWIDTH " +
      std::to_string(kW) + "\nHEIGHT " + std::to_string(kH) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
      std::to_string(kW * kH) + "\nDATA binary\n";
  for (int i = 0; i < kW * kH; ++i) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const bool hole = i % 5 == 2;
    const float xyz[3] = {hole ? nan : 1.0f + 0.5f * static_cast<float>(k),
                          hole ? nan : 0.01f * static_cast<float>(i % kW),
                          hole ? nan : -0.02f * static_cast<float>(i / kW)};
    const char* b = reinterpret_cast<const char*>(xyz);
    c.pcd.append(b, 12);
    c.wire.append(b, 12);
    c.wire.append(4, '\0');
  }
  return c;
}

std::vector<Json> clouds_in(const std::string& recording) {
  std::vector<Json> out;
  for (const Json& line : json_lines(recording))
    if (string_at(line, "type") == kCloudType) out.push_back(line.at("data"));
  return out;
}

TEST(Clouds, RecordedThenPlayedAndReplayedWithTheSameBytes) {
  TempDir dir;
  std::set<std::string> sent;  // the base64 data of each file
  for (int k = 0; k < 3; ++k) {
    const TestCloud c = make_cloud(k);
    dir.write("clouds/frame" + std::to_string(k) + ".pcd", c.pcd);
    sent.insert(base64(c.wire));
  }
  const std::string domain = std::to_string(kDomainCloudRecord);
  const fs::path config = dir.write(
      "clouds.yaml",
      "beckon: 1\ndomain: " + domain +
          "\nclock: realtime\nqos:\n  itest/cloud: {reliability: reliable, depth: 50}\n"
          "instances:\n  - name: clouds\n    plugin: cloud.file\n    params: {files: ['" +
          (dir.path() / "clouds").string() +
          "'], rate: 10, loop: true, frame_id: kinect_depth}\n    remap: {cloud: itest/cloud}\n");
  const fs::path recording = dir.path() / "clouds.jsonl";
  Process record(beckon_argv({"record", "itest/cloud", "-o", recording.string(), "--count", "4",
                              "--wait", "30", "--domain", domain}),
                 dir.path());
  Process run(beckon_argv({"run", config.string(), "--duration", "60"}), dir.path());
  const auto recorded = record.wait(90);
  ASSERT_TRUE(recorded) << record.describe() << run.describe();
  ASSERT_EQ(recorded->code, 0) << record.describe() << run.describe();
  run.send_signal(SIGINT);
  run.wait(30);

  const std::string text = read_file(recording);
  const std::vector<Json> lines = json_lines(text);
  ASSERT_EQ(lines.size(), 5u) << text.substr(0, 2000);  // a header and four clouds
  const std::vector<Json> clouds = clouds_in(text);
  ASSERT_EQ(clouds.size(), 4u);
  std::vector<std::string> recorded_data;
  for (const Json& c : clouds) {
    EXPECT_EQ(number_at(c, "width"), 32);
    EXPECT_EQ(number_at(c, "height"), 24);
    EXPECT_EQ(number_at(c, "point_step"), 16);
    EXPECT_EQ(number_at(c, "row_step"), 32 * 16);
    EXPECT_EQ(c.at("is_dense"), Json(false));
    EXPECT_EQ(c.at("header").at("frame_id"), Json("kinect_depth"));
    ASSERT_TRUE(c.at("data").is_string()) << "bytes are recorded as one base64 string";
    const std::string data = json::to_string(c.at("data"));
    EXPECT_EQ(data.size(), (32u * 24u * 16u + 2) / 3 * 4);
    EXPECT_TRUE(sent.count(data)) << "recorded bytes match no file";
    recorded_data.push_back(data);
  }

  // beckon play: the same bytes, in the recorded order.
  const std::string play_domain = std::to_string(kDomainCloudPlay);
  {
    Process echo(beckon_argv({"echo", "itest/cloud", "--type", kCloudType, "--count", "4",
                              "--timeout", "30", "--domain", play_domain}),
                 dir.path());
    const RunResult play =
        beckon({"play", recording.string(), "--domain", play_domain, "--wait", "20"}, dir, 60);
    EXPECT_EQ(play.exit.code, 0) << play.description;
    const auto e = echo.wait(40);
    ASSERT_TRUE(e) << echo.describe();
    ASSERT_EQ(e->code, 0) << echo.describe() << play.description;
    const std::vector<Json> got = json_lines(echo.out());
    ASSERT_EQ(got.size(), 4u) << echo.describe();
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_EQ(got[i].at("data"), Json(recorded_data[i])) << "sample " << i;
  }

  // replay.file plays the recording in a deployment: the same bytes again.
  {
    const fs::path replay =
        dir.write("replay.yaml",
                  "beckon: 1\ndomain: " + play_domain +
                      "\nclock: realtime\ninstances:\n  - name: session\n    plugin: replay.file\n"
                      "    params: {file: '" +
                      recording.string() + "', loop: true}\n");
    Process echo(beckon_argv({"echo", "itest/cloud", "--type", kCloudType, "--count", "3",
                              "--timeout", "30", "--domain", play_domain}),
                 dir.path());
    ASSERT_TRUE(wait_for_reader("itest/cloud", kDomainCloudPlay, dir)) << echo.describe();
    Process session(beckon_argv({"run", replay.string(), "--duration", "40"}), dir.path());
    const auto e = echo.wait(45);
    ASSERT_TRUE(e) << echo.describe() << session.describe();
    ASSERT_EQ(e->code, 0) << echo.describe() << session.describe();
    const std::vector<Json> got = json_lines(echo.out());
    ASSERT_EQ(got.size(), 3u) << echo.describe();
    for (const Json& g : got) {
      ASSERT_TRUE(g.at("data").is_string());
      EXPECT_TRUE(sent.count(json::to_string(g.at("data")))) << "replayed bytes match no file";
      EXPECT_EQ(number_at(g, "width"), 32);
    }
    session.send_signal(SIGINT);
    session.wait(30);
  }

  // A recording from before base64: the cloud's bytes as an array of numbers still play, and come
  // out as base64.
  {
    const TestCloud c = make_cloud(7);
    std::string numbers;
    for (const char b : c.wire)
      numbers += (numbers.empty() ? "" : ",") + std::to_string(static_cast<unsigned char>(b));
    const fs::path old = dir.write(
        "old.jsonl",
        std::string(
            R"({"format":"beckon-recording","version":1,"topics":[{"topic":"itest/cloud","type":")") +
            kCloudType + R"(","reliable":true,"latched":false}]})" + "\n" +
            R"({"t":1000,"topic":"itest/cloud","data":{)" +
            R"("height":24,"width":32,"fields":[{"name":"x","offset":0,"datatype":7,"count":1},)" +
            R"({"name":"y","offset":4,"datatype":7,"count":1},{"name":"z","offset":8,"datatype":7,"count":1}],)" +
            R"("point_step":16,"row_step":512,"data":[)" + numbers + R"(],"is_dense":false}})" +
            "\n");
    Process echo(beckon_argv({"echo", "itest/cloud", "--type", kCloudType, "--count", "1",
                              "--timeout", "30", "--domain", play_domain}),
                 dir.path());
    const RunResult play =
        beckon({"play", old.string(), "--domain", play_domain, "--wait", "20"}, dir, 60);
    EXPECT_EQ(play.exit.code, 0) << play.description;
    const auto e = echo.wait(40);
    ASSERT_TRUE(e) << echo.describe();
    ASSERT_EQ(e->code, 0) << echo.describe() << play.description;
    const std::vector<Json> got = json_lines(echo.out());
    ASSERT_EQ(got.size(), 1u) << echo.describe();
    EXPECT_EQ(got[0].at("data"), Json(base64(c.wire)));
  }
}

// An unreadable PCD stops the deployment at configure with an error naming the file.
TEST(Clouds, ABrokenPcdFileIsNamed) {
  TempDir dir;
  const fs::path bad = dir.write("clouds/cut.pcd", make_cloud(0).pcd.substr(0, 400));
  const fs::path config =
      dir.write("clouds.yaml",
                "beckon: 1\nclock: replay\ninstances:\n  - name: clouds\n    plugin: cloud.file\n"
                "    params: {files: ['" +
                    bad.string() + "']}\n");
  const RunResult r = beckon({"run", config.string()}, dir, 60);
  EXPECT_EQ(r.exit.code, 1) << r.description;
  EXPECT_TRUE(contains(r.err, "cloud.file: " + bad.string() + ": truncated")) << r.description;
}

}  // namespace
}  // namespace beckon::itest
