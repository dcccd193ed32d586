// lib/deixis: the world file (and its errors, with file and line), each referring expression
// ("that one", "this", "there", "the red one", "the box on the left", "the second chair"),
// when gesture and words disagree or stay too close (ask), words alone, and the question asked.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "beckon/deixis/grounding.hpp"
#include "beckon/deixis/world.hpp"
#include "beckon/text/diagnostic.hpp"

namespace beckon::deixis {
namespace {

// The speaker at the origin faces +x; y is to their left. Two boxes and three chairs.
const char* const kRoom = R"(frame: map
objects:
  - {id: box_red, class: box, position: [3, 1, 0.2], extent: [0.2, 0.2, 0.2], attributes: {colour: red}}
  - {id: box_blue, class: box, position: [3, -1, 0.2], extent: [0.2, 0.2, 0.2], attributes: {colour: blue}}
  - {id: chair_a, class: chair, position: [5, 2, 0.4]}
  - {id: chair_b, class: chair, position: [5, 0, 0.4]}
  - {id: chair_c, class: chair, position: [5, -2, 0.4]}
)";

World room() { return parse_world(kRoom, "room.yaml"); }

using Slots = std::vector<std::pair<std::string, std::string>>;

Referent said(const Slots& slots) { return referent_from_slots(slots, default_attribute_keys()); }

Grounding ground_in_room(const Slots& slots, const std::map<std::string, double>& interest,
                         std::optional<Vec3> floor = std::nullopt) {
  return ground(said(slots), room(), interest, floor, Vec3{0, 0, 1.5}, GroundingOptions{});
}

std::string first_problem(const std::string& yaml) {
  try {
    parse_world(yaml, "w.yaml");
  } catch (const text::DiagnosticError& e) {
    return e.diagnostics().front().str();
  }
  return "no error";
}

TEST(World, ReadsObjectsWithClassAttributesAndExtent) {
  const World w = room();
  EXPECT_EQ(w.frame, "map");
  ASSERT_EQ(w.objects.size(), 5u);
  const Object* red = w.find("box_red");
  ASSERT_NE(red, nullptr);
  EXPECT_EQ(red->cls, "box");
  EXPECT_EQ(red->attributes.at("colour"), "red");
  EXPECT_DOUBLE_EQ(red->position.y, 1.0);
  EXPECT_DOUBLE_EQ(red->extent.z, 0.2);
  EXPECT_DOUBLE_EQ(w.find("chair_a")->extent.x, 0.0) << "no extent: a point";
  EXPECT_TRUE(parse_world("objects: []\n", "empty.yaml").objects.empty());
}

TEST(World, ProblemsNameFileLineAndField) {
  EXPECT_EQ(first_problem("objects:\n  - {id: a, class: box, position: [1, 2]}\n"),
            "w.yaml:2:35: error: object 'a': position must be three finite numbers [x, y, z]");
  EXPECT_EQ(first_problem("objects:\n  - {id: a, class: box, position: [1, 2, .nan]}\n"),
            "w.yaml:2:42: error: object 'a': position must be three finite numbers [x, y, z]");
  EXPECT_EQ(first_problem("objects:\n  - {id: a, class: box, position: [0, 0, 0]}\n"
                          "  - {id: a, class: box, position: [1, 0, 0]}\n"),
            "w.yaml:3:10: error: id 'a' is used twice");
  EXPECT_EQ(first_problem("objects:\n  - {id: a, position: [0, 0, 0]}\n"),
            "w.yaml:2:5: error: object 'a' needs a class");
  EXPECT_EQ(
      first_problem("objects:\n  - {id: a, class: box, position: [0, 0, 0], extent: [1, -1, 1]}\n"),
      "w.yaml:2:58: error: object 'a': extent must be three finite numbers [x, y, z] >= 0");
  EXPECT_EQ(first_problem("objects:\n  - {id: a, class: box, colour: red, position: [0, 0, 0]}\n"),
            "w.yaml:2:25: error: unknown key 'colour' in an object");
  EXPECT_EQ(first_problem("objects: [\n"), "w.yaml:2:1: error: end of sequence flow not found");
}

TEST(World, UpsertReplacesByIdAndRemoveTakesOut) {
  World w = room();
  Object moved = *w.find("chair_b");
  moved.position.x = 7;
  w.upsert(moved);
  EXPECT_EQ(w.objects.size(), 5u);
  EXPECT_DOUBLE_EQ(w.find("chair_b")->position.x, 7.0);
  w.upsert({"lamp", "lamp", {}, {1, 1, 1}, {}});
  EXPECT_EQ(w.objects.size(), 6u);
  EXPECT_TRUE(w.remove("lamp"));
  EXPECT_FALSE(w.remove("lamp"));
  EXPECT_EQ(w.find("lamp"), nullptr);
  EXPECT_EQ(object_problem({"", "box", {}, {}, {}}), "an object needs an id");
  EXPECT_EQ(object_problem({"x", "box", {}, {NAN, 0, 0}, {}}),
            "object 'x': position must be finite");
  EXPECT_EQ(object_problem({"x", "box", {}, {}, {}}), "");
}

TEST(Referent, ReadsObjectAttributesSideOrdinalAndPlace) {
  const Referent r = said({{"object", "chair"},
                           {"color", "red"},
                           {"ordinal", "second"},
                           {"side", "left"},
                           {"action", "go"},
                           {"speaker_azimuth", "10"}});
  EXPECT_EQ(r.cls, "chair");
  EXPECT_EQ(r.attributes.at("colour"), "red") << "color is read as colour";
  EXPECT_EQ(r.attributes.size(), 1u) << "other slots are not attributes";
  EXPECT_EQ(r.ordinal, 2);
  EXPECT_EQ(r.side, pointing::Side::left);
  EXPECT_FALSE(r.deictic_only());
  EXPECT_TRUE(said({{"object", "one"}}).deictic_only()) << "'that one' names no class";
  EXPECT_TRUE(said({{"deixis", "there"}}).place);
  EXPECT_EQ(said({{"ordinal", "3"}}).ordinal, 3);
  EXPECT_EQ(said({{"ordinal", "many"}}).ordinal, 0);
}

TEST(Grounding, ThatOnePicksWhatWasPointedAt) {
  const Grounding g = ground_in_room({{"object", "one"}}, {{"box_blue", 0.9}, {"box_red", 0.1}});
  EXPECT_EQ(g.outcome, Outcome::object);
  EXPECT_EQ(g.target, "box_blue");
  EXPECT_NEAR(g.probability, 1.0, 1e-12) << "only box_blue passed the 0.3 s threshold";
  EXPECT_DOUBLE_EQ(g.point.y, -1.0);
  EXPECT_TRUE(g.by_pointing);
  EXPECT_FALSE(ground_in_room({{"colour", "red"}}, {}).by_pointing) << "the words alone";
}

TEST(Grounding, ThisWithTwoObjectsPointedAtAboutEquallyAsks) {
  const Grounding g = ground_in_room({{"deixis", "this"}}, {{"box_blue", 0.6}, {"box_red", 0.5}});
  EXPECT_EQ(g.outcome, Outcome::ask);
  EXPECT_EQ(g.candidates, (std::vector<std::string>{"box_blue", "box_red"}));
  EXPECT_EQ(g.reason, "candidates within the margin");
  // Clearly more on one: no question.
  const Grounding clear =
      ground_in_room({{"deixis", "this"}}, {{"box_blue", 1.2}, {"box_red", 0.4}});
  EXPECT_EQ(clear.outcome, Outcome::object);
  EXPECT_EQ(clear.target, "box_blue");
  EXPECT_NEAR(clear.probability, 0.75, 1e-12);
}

TEST(Grounding, ThereIsAPointOnTheFloorUnlessThePointingMissedIt) {
  const Grounding g = ground_in_room({{"deixis", "there"}}, {{"chair_b", 0.8}}, Vec3{4, 0.5, 0});
  EXPECT_EQ(g.outcome, Outcome::place);
  EXPECT_DOUBLE_EQ(g.point.x, 4.0);
  // At the sky (no floor point) but at a chair: the chair.
  const Grounding sky = ground_in_room({{"deixis", "there"}}, {{"chair_b", 0.8}});
  EXPECT_EQ(sky.outcome, Outcome::object);
  EXPECT_EQ(sky.target, "chair_b");
  // Neither: nothing, with the reason.
  const Grounding none = ground_in_room({{"deixis", "there"}}, {});
  EXPECT_EQ(none.outcome, Outcome::none);
  EXPECT_EQ(none.reason, "no pointing to say where");
}

TEST(Grounding, TheRedOneFiltersThePointedObjectsByAttribute) {
  const Grounding g =
      ground_in_room({{"object", "one"}, {"colour", "red"}}, {{"box_red", 0.5}, {"box_blue", 0.6}});
  EXPECT_EQ(g.outcome, Outcome::object);
  EXPECT_EQ(g.target, "box_red") << "the words rule out the blue box even with more interest";
  // Without pointing the colour alone is enough: one red object.
  EXPECT_EQ(ground_in_room({{"colour", "red"}}, {}).target, "box_red");
}

TEST(Grounding, TheBoxOnTheLeftIsLeftAsTheSpeakerSeesIt) {
  EXPECT_EQ(ground_in_room({{"object", "box"}, {"side", "left"}}, {}).target, "box_red");
  EXPECT_EQ(ground_in_room({{"object", "box"}, {"side", "right"}}, {}).target, "box_blue");
  // Seen from the other side of the room, left and right swap.
  const Grounding behind =
      ground(said({{"object", "box"}, {"side", "left"}}), room(), {}, {}, Vec3{6, 0, 1.5}, {});
  EXPECT_EQ(behind.target, "box_blue");
  // Nobody seen: left of whom? Nothing rather than a guess.
  const Grounding nobody =
      ground(said({{"object", "box"}, {"side", "left"}}), room(), {}, {}, std::nullopt, {});
  EXPECT_EQ(nobody.outcome, Outcome::none);
  EXPECT_EQ(nobody.reason, "no one seen to tell left from right");
}

TEST(Grounding, TheBoxOnTheLeftWhilePointingRightAsks) {
  const Grounding g = ground_in_room({{"object", "box"}, {"side", "left"}}, {{"box_blue", 1.0}});
  EXPECT_EQ(g.outcome, Outcome::ask);
  EXPECT_EQ(g.reason, "the words and the pointing disagree");
  EXPECT_EQ(g.candidates, (std::vector<std::string>{"box_blue", "box_red"}));
}

TEST(Grounding, TheSecondChairCountsFromTheLeft) {
  EXPECT_EQ(ground_in_room({{"object", "chair"}, {"ordinal", "second"}}, {}).target, "chair_b");
  EXPECT_EQ(ground_in_room({{"object", "chair"}, {"ordinal", "1"}}, {}).target, "chair_a");
  EXPECT_EQ(
      ground_in_room({{"object", "chair"}, {"ordinal", "first"}, {"side", "right"}}, {}).target,
      "chair_c");
  const Grounding fourth = ground_in_room({{"object", "chair"}, {"ordinal", "fourth"}}, {});
  EXPECT_EQ(fourth.outcome, Outcome::none);
  EXPECT_EQ(fourth.reason, "there are only 3 of chair");
}

TEST(Grounding, WordsAloneAskWhenTheyFitSeveral) {
  const Grounding g = ground_in_room({{"object", "chair"}}, {{"chair_c", 0.1}});
  EXPECT_EQ(g.outcome, Outcome::ask);
  EXPECT_EQ(g.candidates.front(), "chair_c") << "the little interest there was orders the question";
  EXPECT_EQ(g.candidates.size(), 3u);
  EXPECT_EQ(ground_in_room({{"object", "table"}}, {}).reason, "nothing here is a table");
  EXPECT_EQ(ground_in_room({{"object", "one"}}, {}).reason, "no pointing to say which one");
}

TEST(Grounding, AnEmptyWorldGroundsNothingButStillFindsTheFloor) {
  const World empty;
  const Grounding g = ground(said({{"object", "one"}}), empty, {}, {}, {}, {});
  EXPECT_EQ(g.outcome, Outcome::none);
  const Grounding there = ground(said({{"deixis", "there"}}), empty, {}, Vec3{2, 0, 0}, {}, {});
  EXPECT_EQ(there.outcome, Outcome::place);
}

TEST(Question, NamesCandidatesByWhatTellsThemApart) {
  const World w = room();
  const Vec3 eye{0, 0, 1.5};
  EXPECT_EQ(question_between(distinguishing_names(w, {"box_red", "box_blue"}, eye)),
            "Do you mean the red box or the blue box?");
  EXPECT_EQ(question_between(distinguishing_names(w, {"chair_c", "chair_a"}, eye)),
            "Do you mean the chair on the right or the chair on the left?");
  EXPECT_EQ(question_between(distinguishing_names(w, {"box_red", "chair_a"}, eye)),
            "Do you mean the box or the chair?");
  EXPECT_EQ(question_between(distinguishing_names(w, {"chair_a", "chair_b", "chair_c"}, eye)),
            "Do you mean the chair chair_a, the chair chair_b or the chair chair_c?");
}

}  // namespace
}  // namespace beckon::deixis
