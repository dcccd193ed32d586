// The map of known rooms (plugins/fusion/interpreter/rooms.hpp): the k-d tree against a linear
// search, the YAML file (seed 001's format) and its errors, a save killed at any moment, and
// seed 001's three answer bands at their boundaries.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "rooms.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace beckon::rooms;

namespace {

using beckon::test::TempDir;

std::string error_of(const fs::path& file) {
  try {
    RoomMap::load(file);
  } catch (const RoomsError& e) {
    return e.what();
  }
  return "";
}

TEST(RoomsKdTree, FindsWhatALinearSearchFinds) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coordinate(-50, 50);
  std::vector<std::pair<std::string, Point>> points;
  for (int i = 0; i < 500; ++i) points.push_back({"r" + std::to_string(i), {coordinate(rng), coordinate(rng)}});
  points.push_back({"twin_a", {1, 1}});  // equal points and distances are ordered by name
  points.push_back({"twin_b", {1, 1}});
  const KdTree tree(points);
  for (int q = 0; q < 300; ++q) {
    const Point query = q == 0 ? Point{1, 1} : Point{coordinate(rng) * 1.2, coordinate(rng) * 1.2};
    std::vector<Nearby> linear;
    for (const auto& [name, p] : points) linear.push_back({name, p, std::hypot(p.x - query.x, p.y - query.y)});
    std::sort(linear.begin(), linear.end(), [](const Nearby& a, const Nearby& b) {
      return a.distance < b.distance || (a.distance == b.distance && a.name < b.name);
    });
    for (const std::size_t k : {1u, 3u, 7u}) {
      const auto found = tree.nearest(query, k);
      ASSERT_EQ(found.size(), k);
      for (std::size_t i = 0; i < k; ++i) {
        EXPECT_EQ(found[i].name, linear[i].name) << q << " k=" << k << " i=" << i;
        EXPECT_DOUBLE_EQ(found[i].distance, linear[i].distance);
      }
    }
  }
  EXPECT_TRUE(KdTree().nearest({0, 0}, 3).empty());
  EXPECT_EQ(KdTree({{"only", {2, 2}}}).nearest({0, 0}, 5).size(), 1u);
}

TEST(RoomsFile, ReadsTheSeedsFormatAndWritesItBackExactly) {
  TempDir dir;
  const fs::path file = dir.write("rooms.yaml",
                                  "rooms:\n  museum: [101.75370992339758, 25.827493249080124]\n"
                                  "  students: [64.049280012579161, 14.680146656916876]\n");
  RoomMap map = RoomMap::load(file);
  ASSERT_EQ(map.rooms().size(), 2u);
  EXPECT_DOUBLE_EQ(map.find("museum")->x, 101.75370992339758);
  map.label("big_laboratory", {0.1 + 0.2, -7});
  map.label("museum", {100, 25});  // relabelled: moved
  map.save(file);
  const RoomMap back = RoomMap::load(file);
  ASSERT_EQ(back.rooms().size(), 3u);
  EXPECT_EQ(back.find("big_laboratory")->x, 0.1 + 0.2);  // bit-exact
  EXPECT_EQ(back.find("museum")->x, 100);
  EXPECT_FALSE(back.find("kitchen"));
  for (const auto& e : fs::directory_iterator(dir.path())) EXPECT_EQ(e.path(), file);  // no .part left
  EXPECT_TRUE(RoomMap::load(dir.path() / "none.yaml", true).rooms().empty());
  EXPECT_TRUE(RoomMap::load(dir.write("empty.yaml", "rooms:\n")).rooms().empty());
  EXPECT_THROW(map.label("Big Lab", {0, 0}), std::invalid_argument);
  EXPECT_THROW(map.label("lab", {NAN, 0}), std::invalid_argument);
}

TEST(RoomsFile, ACorruptFileIsNamedWithItsLine) {
  TempDir dir;
  const auto expect = [&](const std::string& text, const std::string& where, const std::string& what) {
    const fs::path f = dir.write("r.yaml", text);
    const std::string e = error_of(f);
    EXPECT_NE(e.find(f.string() + where), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  expect("rooms:\n  kitchen: [1, 2\n", ":", "not YAML");
  expect("places:\n  kitchen: [1, 2]\n", ":", "a rooms file is a mapping");
  expect("rooms:\n  kitchen: [1, 2]\n  Big Lab: [3, 4]\n", ":3", "'Big Lab' is not a room name");
  expect("rooms:\n  kitchen: [1]\n", ":2", "needs [x, y]");
  expect("rooms:\n  kitchen: [one, 2]\n", ":2", "must be numbers");
  expect("rooms:\n  kitchen: [.nan, 2]\n", ":2", "must be finite");
  EXPECT_NE(error_of(dir.path() / "absent.yaml").find("no rooms file"), std::string::npos);
}

// A save killed at any moment leaves the old file or the new one, always readable.
TEST(RoomsFile, SurvivesAKillDuringASave) {
  TempDir dir;
  const fs::path file = dir.path() / "rooms.yaml";
  RoomMap small, big;
  small.label("kitchen", {1, 2});
  for (int i = 0; i < 2000; ++i) big.label("room_" + std::to_string(i), {double(i), -double(i)});
  small.save(file);
  std::mt19937 rng(5);
  int saw_small = 0, saw_big = 0;
  for (int round = 0; round < 25; ++round) {
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (;;) {
        big.save(file);
        small.save(file);
      }
    }
    ::usleep(std::uniform_int_distribution<unsigned>(200, 20000)(rng));
    ::kill(child, SIGKILL);
    ::waitpid(child, nullptr, 0);
    const RoomMap now = RoomMap::load(file);  // throws if half written
    ASSERT_TRUE(now.rooms().size() == 1 || now.rooms().size() == 2000) << now.rooms().size();
    (now.rooms().size() == 1 ? saw_small : saw_big)++;
  }
  EXPECT_EQ(saw_small + saw_big, 25);
}

TEST(RoomsAnswers, TheSeedsThreeBandsAtTheirBoundaries) {
  RoomMap map;
  EXPECT_EQ(where_am_i(map, {0, 0}), "I do not know any rooms yet");
  map.label("big_laboratory", {0, 0});
  map.label("kitchen", {100, 0});
  EXPECT_EQ(where_am_i(map, {0.999, 0}), "I am in the big laboratory");
  EXPECT_EQ(where_am_i(map, {1.0, 0}), "I am near the big laboratory");
  EXPECT_EQ(where_am_i(map, {0, 3.0}), "I am near the big laboratory");
  EXPECT_EQ(where_am_i(map, {0, -3.001}), "I am near the big laboratory, which is 3 meters away");
  EXPECT_EQ(where_am_i(map, {20.4, 0}), "I am near the big laboratory, which is 20 meters away");
  EXPECT_EQ(where_am_i(map, {99.5, 0}), "I am in the kitchen");
  map.label("office", {3, 0});
  map.label("museum", {0, 1});
  EXPECT_EQ(places_near(map, {0, 0}), "Near me are the big laboratory (0 meters), the museum (1 meter) and the office (3 meters)");
  EXPECT_EQ(places_near(map, {100, 1}), "Near me is the kitchen (1 meter)");
  EXPECT_EQ(places_near(map, {50, 50}), "I know no places within 10 meters");
}

}  // namespace
