// fusion.integrator (seed 000 §V, Table I).
//
// Decision core (integrator.hpp, no DDS): every rule and timing edge with explicit host times —
// the window closing just before and just after, "go" + pointing and "come here" + speaker
// direction in both orders, stop pre-empting and cancelling, agreeing commands fused once,
// conflicting ones by winner-takes-all (and the near-tie rule), lone commands after the window,
// rejected / weak / unknown / non-finite inputs, and the mapping tables from the config.
//
// Plugin: the real library in a host::Runtime under the replay clock, fed over the bus.
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "beckon/host/runtime.hpp"
#include "integrator.hpp"
#include "plugin_test.hpp"

#ifndef BECKON_BUILD_PLUGIN_DIR
#error "BECKON_BUILD_PLUGIN_DIR must be defined"
#endif

namespace beckon::test {
namespace {

namespace f = beckon::fusion;

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::int64_t at(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }
bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

f::Config config() {
  f::Config c;
  c.speech = f::parse_mapping({{"forward", "forward"},
                               {"backward", "backward"},
                               {"left", "left"},
                               {"right", "right"},
                               {"stop", "stop"},
                               {"slower", "slower"},
                               {"faster", "faster"},
                               {"go", "go_there"},
                               {"come", "come_here"}},
                              "speech", false);
  c.gestures = f::parse_mapping({{"high_arm_wave", "stop"},
                                 {"forward_punch", "forward"},
                                 {"horizontal_arm_wave", "left"},
                                 {"side_boxing", "right"},
                                 {"draw_circle", "faster"}},
                                "gestures", true);
  return c;
}

f::SpeechInput said(const std::string& action, double confidence = 0.8, f::Slots slots = {},
                    const std::string& modality = "speech") {
  return f::SpeechInput{action, confidence, modality, std::move(slots), action};
}

f::GestureInput waved(const std::string& label, double confidence = 0.7,
                      std::vector<std::pair<std::string, double>> distribution = {}) {
  f::GestureInput g;
  g.label = label;
  g.confidence = confidence;
  g.distribution = distribution.empty()
                       ? std::vector<std::pair<std::string, double>>{{label, confidence}}
                       : std::move(distribution);
  return g;
}

f::PointingInput pointed(double angle_rad, double confidence = 0.9, std::int64_t stamp = 0) {
  return f::PointingInput{angle_rad, confidence, stamp, "right"};
}

std::map<std::string, std::string> slot_map(const f::Slots& slots) {
  return {slots.begin(), slots.end()};
}

// The core with everything it decided and noted, in order.
struct Core {
  f::Integrator core;
  std::vector<f::Decision> decisions;
  std::vector<std::string> notes;

  explicit Core(f::Config c = config()) : core(std::move(c)) {}

  // Each call returns how many commands it produced.
  std::size_t take(const f::Output& out) {
    for (const auto& n : out.notes) notes.push_back(n.text);
    decisions.insert(decisions.end(), out.decisions.begin(), out.decisions.end());
    return out.decisions.size();
  }
  std::size_t speech(const f::SpeechInput& in, double t) { return take(core.speech(in, at(t))); }
  std::size_t gesture(const f::GestureInput& in, double t) { return take(core.gesture(in, at(t))); }
  std::size_t pointing(const f::PointingInput& in, double t) {
    return take(core.pointing(in, at(t)));
  }
  std::size_t direction(double azimuth_rad, double confidence, double t) {
    return take(core.direction(f::DirectionInput{azimuth_rad, confidence}, at(t)));
  }
  std::size_t advance(double t) { return take(core.advance(at(t))); }
  bool noted(const std::string& part) const {
    for (const auto& n : notes)
      if (contains(n, part)) return true;
    return false;
  }
};

// --- configuration -------------------------------------------------------------------------

TEST(FusionMapping, TablesFromTheConfigMapNamesToCommands) {
  const auto speech = f::parse_mapping(
      {{"ahead", "forward"}, {"go", "go_there"}, {"come", "come_here"}}, "speech", false);
  EXPECT_EQ(speech.at("ahead"), f::Command::forward);
  EXPECT_EQ(speech.at("go"), f::Command::go_there);
  EXPECT_EQ(speech.at("come"), f::Command::come_here);
  const auto gestures =
      f::parse_mapping({{"jogging", "faster"}, {"bend", "stop"}}, "gestures", true);
  EXPECT_EQ(gestures.at("jogging"), f::Command::faster);
  EXPECT_EQ(gestures.at("bend"), f::Command::stop);
  for (const auto c : {f::Command::forward, f::Command::backward, f::Command::left,
                       f::Command::right, f::Command::slower, f::Command::faster, f::Command::stop,
                       f::Command::go_there, f::Command::come_here})
    EXPECT_EQ(f::command_named(f::to_string(c)), c);
  EXPECT_FALSE(f::command_named("fly"));
}

TEST(FusionMapping, BadTablesAndNumbersAreRefused) {
  const auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  std::string m = message([] { f::parse_mapping({{"jump", "fly"}}, "speech", false); });
  EXPECT_TRUE(contains(m, "parameter 'speech'") && contains(m, "'jump'") && contains(m, "'fly'"))
      << m;
  m = message([] { f::parse_mapping({{"", "stop"}}, "gestures", true); });
  EXPECT_TRUE(contains(m, "parameter 'gestures'") && contains(m, "empty name")) << m;
  // A gesture alone cannot say where "there" is: complementary commands need speech.
  m = message([] { f::parse_mapping({{"draw_x", "go_there"}}, "gestures", true); });
  EXPECT_TRUE(contains(m, "'draw_x'") && contains(m, "needs speech")) << m;
  m = message([] { f::parse_mapping({{"hand_catch", "come_here"}}, "gestures", true); });
  EXPECT_TRUE(contains(m, "needs speech")) << m;

  const auto refused = [&](auto&& change, const std::string& what) {
    f::Config c = config();
    change(c);
    const std::string text = message([&] { f::Integrator core(c); });
    EXPECT_TRUE(contains(text, what)) << text;
  };
  refused([](f::Config& c) { c.window_s = -1; }, "window");
  refused([](f::Config& c) { c.window_s = kNaN; }, "window");
  refused([](f::Config& c) { c.min_confidence = 1.5; }, "min_confidence");
  refused([](f::Config& c) { c.tie_margin = kNaN; }, "tie_margin");
  refused([](f::Config& c) { c.go_distance = -0.5; }, "go_distance");
  refused([](f::Config& c) { c.approach_distance = 1e9; }, "approach_distance");
  refused([](f::Config& c) { c.speech.clear(), c.gestures.clear(); }, "both empty");
  refused([](f::Config& c) { c.gestures["draw_x"] = f::Command::go_there; }, "needs speech");
}

// --- Table I, case 1: "go", then a pointing ------------------------------------------------

TEST(FusionTableI, Case1SayGoThenPoint) {
  Core r;
  EXPECT_EQ(r.speech(said("go", 0.8), 10.0), 0u);  // waits for the direction
  EXPECT_EQ(r.core.deadline(), at(13.0));
  EXPECT_EQ(r.advance(12.0), 0u);
  // Seed 000: negative = to the left. 30 degrees to the left is a turn of +30 (counter-clockwise).
  EXPECT_EQ(r.pointing(pointed(-kPi / 6, 0.9), 12.0), 1u);
  const f::Decision& d = r.decisions.at(0);
  EXPECT_EQ(d.action, "go");
  EXPECT_EQ(slot_map(d.slots), (std::map<std::string, std::string>{{"angle", "30"}}));
  EXPECT_DOUBLE_EQ(d.confidence, 0.8 * 0.9);
  EXPECT_EQ(d.modalities, (std::vector<std::string>{"speech", "pointing"}));
  EXPECT_TRUE(contains(d.text, "go there")) << d.text;
  EXPECT_FALSE(r.core.deadline());  // nothing pending any more
  EXPECT_EQ(r.advance(20.0), 0u);
}

// --- Table I, case 2: a pointing, then "go" ------------------------------------------------

TEST(FusionTableI, Case2PointThenSayGo) {
  Core r;
  EXPECT_EQ(r.pointing(pointed(kPi / 4, 1.0), 5.0),
            0u);  // 45 degrees to the right: not a command alone
  EXPECT_FALSE(r.core.deadline());
  EXPECT_EQ(r.speech(said("go", 0.9), 7.5), 1u);  // executed at once: the direction is there
  EXPECT_EQ(r.decisions.at(0).action, "go");
  EXPECT_EQ(slot_map(r.decisions[0].slots).at("angle"), "-45");
  EXPECT_DOUBLE_EQ(r.decisions[0].confidence, 0.9);
  EXPECT_EQ(r.advance(100.0), 0u);
}

// --- Table I, case 3: the same command from both -------------------------------------------

TEST(FusionTableI, Case3SameCommandFromBothIsExecutedOnceWithFusedConfidence) {
  Core r;
  EXPECT_EQ(r.speech(said("forward", 0.8, {{"distance", "2"}}), 1.0), 0u);
  EXPECT_EQ(r.gesture(waved("forward_punch", 0.7), 2.0), 1u);  // decided as soon as both are there
  const f::Decision& d = r.decisions.at(0);
  EXPECT_EQ(d.action, "forward");
  EXPECT_EQ(slot_map(d.slots),
            (std::map<std::string, std::string>{{"distance", "2"}}));  // speech's slot kept
  EXPECT_NEAR(d.confidence, 1 - (1 - 0.8) * (1 - 0.7), 1e-12);         // 0.94
  EXPECT_EQ(d.modalities, (std::vector<std::string>{"speech", "gesture"}));
  EXPECT_TRUE(contains(d.text, "agree")) << d.text;
  EXPECT_EQ(r.advance(10.0), 0u);  // once, not again when the window would have closed
  EXPECT_EQ(r.decisions.size(), 1u);
}

TEST(FusionTableI, Case3GestureFirstAlsoFuses) {
  Core r;
  EXPECT_EQ(r.gesture(waved("horizontal_arm_wave", 0.6), 0.0), 0u);
  EXPECT_EQ(r.speech(said("left", 0.5, {{"angle", "45"}}, "text"), 2.9), 1u);
  EXPECT_EQ(r.decisions.at(0).action, "left");
  EXPECT_EQ(slot_map(r.decisions[0].slots).at("angle"), "45");
  EXPECT_NEAR(r.decisions[0].confidence, 0.8, 1e-12);  // 1 - 0.4 * 0.5
  EXPECT_EQ(r.decisions[0].modalities, (std::vector<std::string>{"text", "gesture"}));
}

// --- Table I, case 4: different commands ---------------------------------------------------

TEST(FusionTableI, Case4DifferentCommandsWinnerTakesAll) {
  {
    Core r;  // speech more confident
    r.speech(said("left", 0.9), 0.0);
    EXPECT_EQ(r.gesture(waved("side_boxing", 0.6), 1.0), 1u);
    EXPECT_EQ(r.decisions.at(0).action, "left");
    EXPECT_DOUBLE_EQ(r.decisions[0].confidence, 0.9);
    EXPECT_EQ(r.decisions[0].modalities, std::vector<std::string>{"speech"});
    EXPECT_TRUE(contains(r.decisions[0].text, "wins over")) << r.decisions[0].text;
    EXPECT_EQ(r.advance(10.0), 0u);  // the loser is not executed later
  }
  {
    Core r;  // gesture more confident, and first
    r.gesture(waved("side_boxing", 0.8), 0.0);
    EXPECT_EQ(r.speech(said("faster", 0.6), 0.5), 1u);
    EXPECT_EQ(r.decisions.at(0).action, "right");
    EXPECT_DOUBLE_EQ(r.decisions[0].confidence, 0.8);
    EXPECT_EQ(r.decisions[0].modalities, std::vector<std::string>{"gesture"});
    EXPECT_EQ(r.advance(10.0), 0u);
    EXPECT_EQ(r.decisions.size(), 1u);
  }
}

TEST(FusionRules, NearTieIsBrokenByTheGestureDistributionsShareOfTheSpokenCommand) {
  // speech left 0.70 vs gesture right 0.72: within tie_margin 0.05.
  {
    Core r;  // the gesture recogniser gives "left" a share of 0.2: 1-(0.3)(0.8) = 0.76 >= 0.72
    r.speech(said("left", 0.70), 0.0);
    r.gesture(waved("side_boxing", 0.72,
                    {{"side_boxing", 0.72}, {"horizontal_arm_wave", 0.2}, {"hammer", 0.08}}),
              1.0);
    ASSERT_EQ(r.decisions.size(), 1u);
    EXPECT_EQ(r.decisions[0].action, "left");
    EXPECT_DOUBLE_EQ(r.decisions[0].confidence, 0.70);
    EXPECT_TRUE(contains(r.decisions[0].text, "near-tie")) << r.decisions[0].text;
  }
  {
    Core r;  // no share for "left": the more confident gesture wins
    r.speech(said("left", 0.70), 0.0);
    r.gesture(waved("side_boxing", 0.72, {{"side_boxing", 0.72}, {"hammer", 0.28}}), 1.0);
    ASSERT_EQ(r.decisions.size(), 1u);
    EXPECT_EQ(r.decisions[0].action, "right");
  }
  {
    Core r;  // outside the margin the share does not matter: 0.60 vs 0.72
    r.speech(said("left", 0.60), 0.0);
    r.gesture(waved("side_boxing", 0.72, {{"side_boxing", 0.72}, {"horizontal_arm_wave", 0.28}}),
              1.0);
    ASSERT_EQ(r.decisions.size(), 1u);
    EXPECT_EQ(r.decisions[0].action, "right");
  }
  {
    f::Config c = config();
    c.tie_margin = 0;  // exact tie only: speech wins it
    Core r(c);
    r.speech(said("left", 0.5), 0.0);
    r.gesture(waved("side_boxing", 0.5, {{"side_boxing", 0.5}, {"hammer", 0.5}}), 1.0);
    ASSERT_EQ(r.decisions.size(), 1u);
    EXPECT_EQ(r.decisions[0].action, "left");
  }
}

// --- Table I, case 5: one modality alone ---------------------------------------------------

TEST(FusionTableI, Case5SingleCommandIsExecutedWhenTheWindowCloses) {
  Core r;
  EXPECT_EQ(r.speech(said("backward", 0.7, {{"distance", "0.5"}}), 4.0), 0u);
  EXPECT_EQ(r.core.deadline(), at(7.0));
  EXPECT_EQ(r.advance(6.999), 0u);  // just before
  EXPECT_EQ(r.advance(7.0), 1u);    // the window has closed
  EXPECT_EQ(r.decisions.at(0).action, "backward");
  EXPECT_EQ(slot_map(r.decisions[0].slots).at("distance"), "0.5");
  EXPECT_DOUBLE_EQ(r.decisions[0].confidence, 0.7);
  EXPECT_EQ(r.decisions[0].modalities, std::vector<std::string>{"speech"});
  EXPECT_TRUE(contains(r.decisions[0].text, "alone")) << r.decisions[0].text;
  EXPECT_FALSE(r.core.deadline());

  EXPECT_EQ(r.gesture(waved("draw_circle", 0.66), 20.0), 0u);
  EXPECT_EQ(r.advance(22.9), 0u);
  EXPECT_EQ(r.advance(23.5), 1u);  // a late timer still decides, once
  EXPECT_EQ(r.decisions.at(1).action, "faster");
  EXPECT_EQ(r.decisions[1].modalities, std::vector<std::string>{"gesture"});
  EXPECT_EQ(r.advance(30.0), 0u);
}

// --- timing edges --------------------------------------------------------------------------

TEST(FusionTiming, OtherModalityJustInsideTheWindowFusesJustOutsideDoesNot) {
  {
    Core r;
    r.speech(said("forward", 0.8), 0.0);
    EXPECT_EQ(r.gesture(waved("forward_punch", 0.7), 2.999), 1u);
    EXPECT_EQ(r.decisions.at(0).modalities.size(), 2u);
  }
  {
    Core r;  // at exactly the window the first command has gone alone; the second starts anew
    r.speech(said("forward", 0.8), 0.0);
    EXPECT_EQ(r.gesture(waved("forward_punch", 0.7), 3.0), 1u);
    EXPECT_EQ(r.decisions.at(0).modalities, std::vector<std::string>{"speech"});
    EXPECT_EQ(r.core.deadline(), at(6.0));
    EXPECT_EQ(r.advance(6.0), 1u);
    EXPECT_EQ(r.decisions.at(1).modalities, std::vector<std::string>{"gesture"});
  }
}

TEST(FusionTiming, GoWaitsForItsPointingOnlyForTheWindow) {
  {
    Core r;
    r.speech(said("go"), 0.0);
    EXPECT_EQ(r.pointing(pointed(0.1), 2.999), 1u);
  }
  {
    Core r;
    r.speech(said("go"), 0.0);
    EXPECT_EQ(r.advance(3.0), 0u);  // no direction: nothing to execute
    EXPECT_TRUE(r.noted("no pointing within 3 s")) << (r.notes.empty() ? "" : r.notes.back());
    EXPECT_EQ(r.pointing(pointed(0.1), 3.0), 0u);  // too late: a pointing alone is no command
    EXPECT_TRUE(r.decisions.empty());
  }
  {
    Core r;  // a pointing must come less than a window before the go
    r.pointing(pointed(0.1), 0.0);
    EXPECT_EQ(r.speech(said("go"), 2.999), 1u);
  }
  {
    Core r;
    r.pointing(pointed(0.1), 0.0);
    EXPECT_EQ(r.speech(said("go"), 3.0), 0u);
    EXPECT_EQ(r.advance(6.0), 0u);
    EXPECT_TRUE(r.decisions.empty());
  }
}

TEST(FusionTiming, OnePointingAnswersOneGo) {
  Core r;
  r.pointing(pointed(-0.2), 0.0);
  EXPECT_EQ(r.speech(said("go"), 1.0), 1u);
  EXPECT_EQ(r.speech(said("go"), 1.5), 0u);  // needs a new pointing
  EXPECT_EQ(r.pointing(pointed(0.3), 2.0), 1u);
  EXPECT_EQ(slot_map(r.decisions.at(1).slots).at("angle"),
            "-17.19");  // -0.3 rad, rounded to 0.01 deg
}

TEST(FusionTiming, SameModalityAgainDecidesTheEarlierCommandFirst) {
  Core r;
  r.speech(said("forward"), 0.0);
  EXPECT_EQ(r.speech(said("left"), 1.0), 1u);  // forward goes alone now, not lost
  EXPECT_EQ(r.decisions.at(0).action, "forward");
  EXPECT_EQ(r.core.deadline(), at(4.0));  // left waits its own window
  EXPECT_EQ(r.advance(4.0), 1u);
  EXPECT_EQ(r.decisions.at(1).action, "left");
}

TEST(FusionTiming, WindowZeroExecutesAtOnce) {
  f::Config c = config();
  c.window_s = 0;
  Core r(c);
  EXPECT_EQ(r.speech(said("slower"), 1.0), 1u);
  EXPECT_EQ(r.gesture(waved("draw_circle"), 1.0), 1u);
  EXPECT_FALSE(r.core.deadline());
}

// --- complementary: come here --------------------------------------------------------------

TEST(FusionComeHere, SpeakerAzimuthInTheIntentApproachesAtOnce) {
  Core r;
  EXPECT_EQ(r.speech(said("come", 0.85, {{"speaker_azimuth", "-40"}, {"distance", "1.5"}}), 0.0),
            1u);
  const f::Decision& d = r.decisions.at(0);
  EXPECT_EQ(d.action, "approach");
  EXPECT_EQ(slot_map(d.slots),
            (std::map<std::string, std::string>{{"angle", "-40"}, {"distance", "1.5"}}));
  EXPECT_DOUBLE_EQ(d.confidence, 0.85);
  EXPECT_EQ(d.modalities, std::vector<std::string>{"speech"});
  EXPECT_FALSE(r.core.deadline());
}

TEST(FusionComeHere, SpeakerDirectionBeforeOrAfterTheWords) {
  {
    Core r;  // direction first (audio.direction measures while the person speaks)
    r.direction(kPi / 2, 0.8, 0.0);  // 90 degrees to the left
    EXPECT_EQ(r.speech(said("come", 0.9), 1.0), 1u);
    EXPECT_EQ(r.decisions.at(0).action, "approach");
    EXPECT_EQ(slot_map(r.decisions[0].slots).at("angle"), "90");
    EXPECT_DOUBLE_EQ(r.decisions[0].confidence, 0.9 * 0.8);
    EXPECT_EQ(r.decisions[0].modalities, (std::vector<std::string>{"speech", "direction"}));
  }
  {
    Core r;  // words first
    EXPECT_EQ(r.speech(said("come", 0.9), 0.0), 0u);
    EXPECT_EQ(r.direction(-kPi / 3, 0.5, 2.5), 1u);
    EXPECT_EQ(slot_map(r.decisions.at(0).slots).at("angle"), "-60");
  }
  {
    Core r;  // too old, too weak, not finite, too late: no direction, nothing executed
    r.direction(0.3, 0.9, 0.0);
    r.speech(said("come", 0.9), 3.0);
    r.direction(0.3, 0.1, 4.0);   // below min_confidence
    r.direction(kNaN, 0.9, 4.5);  // never a NaN angle
    EXPECT_EQ(r.advance(6.0), 0u);
    EXPECT_TRUE(r.noted("no speaker direction")) << (r.notes.empty() ? "" : r.notes.back());
    r.direction(0.3, 0.9, 6.0);
    EXPECT_TRUE(r.decisions.empty());
  }
  {
    Core r;  // a speaker_azimuth slot that is not a number is not used: the bus direction is
    r.speech(said("come", 0.9, {{"speaker_azimuth", "nan"}}), 0.0);
    EXPECT_TRUE(r.noted("speaker_azimuth"));
    EXPECT_EQ(r.direction(0.0, 1.0, 1.0), 1u);
    EXPECT_EQ(slot_map(r.decisions.at(0).slots).at("angle"), "0");
  }
}

TEST(FusionComeHere, DistanceFallbacksFromTheConfig) {
  f::Config c = config();
  c.go_distance = 1.5;
  c.approach_distance = 0.75;
  Core r(c);
  r.speech(said("come", 0.9, {{"speaker_azimuth", "10"}}), 0.0);
  r.pointing(pointed(0.0), 1.0);
  r.speech(said("go", 0.9), 1.5);
  r.pointing(pointed(0.0), 2.0);
  r.speech(said("go", 0.9, {{"distance", "3"}}), 2.5);
  ASSERT_EQ(r.decisions.size(), 3u);
  EXPECT_EQ(slot_map(r.decisions[0].slots).at("distance"), "0.75");
  EXPECT_EQ(slot_map(r.decisions[1].slots).at("distance"), "1.5");
  EXPECT_EQ(slot_map(r.decisions[2].slots).at("distance"), "3");  // what the person said wins
  Core none;  // default 0: no distance slot, the backend's default applies
  none.speech(said("come", 0.9, {{"speaker_azimuth", "10"}}), 0.0);
  EXPECT_EQ(slot_map(none.decisions.at(0).slots).count("distance"), 0u);
}

// --- stop ----------------------------------------------------------------------------------

TEST(FusionStop, StopIsForwardedAtOnceAndCancelsEverythingPending) {
  Core r;
  r.speech(said("forward", 0.9), 0.0);
  EXPECT_EQ(r.gesture(waved("high_arm_wave", 0.5), 0.1), 1u);  // no window, whatever is pending
  EXPECT_EQ(r.decisions.at(0).action, "stop");
  EXPECT_DOUBLE_EQ(r.decisions[0].confidence, 0.5);
  EXPECT_EQ(r.decisions[0].modalities, std::vector<std::string>{"gesture"});
  EXPECT_TRUE(r.noted("stop cancels speech 'forward'"));
  EXPECT_FALSE(r.core.deadline());
  EXPECT_EQ(r.advance(10.0), 0u);  // the forward never comes

  // A pending "go" and the pointing it could use are cancelled too.
  r.pointing(pointed(0.5), 20.0);
  r.gesture(waved("side_boxing"), 20.5);
  EXPECT_EQ(r.speech(said("stop", 0.6, {{"distance", "nan"}}), 21.0),
            1u);  // a bad slot never blocks a stop
  EXPECT_EQ(r.decisions.at(1).action, "stop");
  EXPECT_EQ(r.speech(said("go"), 21.5), 0u);
  EXPECT_EQ(r.advance(30.0), 0u);
  EXPECT_EQ(r.decisions.size(), 2u);
}

TEST(FusionStop, StopFromBothModalitiesIsSentOnce) {
  Core r;
  EXPECT_EQ(r.speech(said("stop", 0.9), 0.0), 1u);
  EXPECT_EQ(r.gesture(waved("high_arm_wave", 0.8), 1.0), 0u);  // the same stop, confirmed
  EXPECT_TRUE(r.noted("confirms the stop"));
  EXPECT_EQ(r.speech(said("stop", 0.9), 1.5), 1u);  // the person said it again: sent again
  EXPECT_EQ(r.gesture(waved("high_arm_wave", 0.8), 5.0), 1u);  // a window later: a new stop
  r.speech(said("forward"), 8.5);                              // a window after the stop
  r.advance(11.5);                                             // forward sent: the stop is over
  EXPECT_EQ(r.gesture(waved("high_arm_wave", 0.8), 12.0), 1u);  // so this one is sent
  ASSERT_EQ(r.decisions.size(), 5u);
  EXPECT_EQ(r.decisions[3].action, "forward");
}

// Stop never waits, so in a conflict with stop the other command may come after it: it is the
// conflict's losing half (stop wins), once; the stopping modality itself is heard at once.
TEST(FusionStop, ACommandFromTheOtherModalityJustAfterAStopLosesToIt) {
  Core r;
  EXPECT_EQ(r.gesture(waved("high_arm_wave", 0.8), 0.0), 1u);
  EXPECT_EQ(r.speech(said("right", 0.97), 1.0), 0u);
  EXPECT_TRUE(r.noted("conflicts with the stop just forwarded: stop wins"));
  EXPECT_EQ(r.advance(10.0), 0u);  // not executed later either
  ASSERT_EQ(r.decisions.size(), 1u);
  EXPECT_EQ(r.decisions[0].action, "stop");

  Core again;
  again.speech(said("stop", 0.9), 0.0);
  again.gesture(waved("side_boxing", 0.9), 1.0);   // the conflict's other half: dropped
  again.gesture(waved("side_boxing", 0.9), 2.0);   // shown again: meant
  EXPECT_EQ(again.advance(5.1), 1u);
  ASSERT_EQ(again.decisions.size(), 2u);
  EXPECT_EQ(again.decisions[1].action, "right");

  Core same;
  same.speech(said("stop", 0.9), 0.0);
  same.speech(said("forward", 0.9), 1.0);  // the same person goes on: not a conflict
  EXPECT_EQ(same.advance(4.1), 1u);
  ASSERT_EQ(same.decisions.size(), 2u);
  EXPECT_EQ(same.decisions[1].action, "forward");

  Core late;
  late.gesture(waved("high_arm_wave", 0.8), 0.0);
  late.speech(said("left", 0.9), 3.0);  // exactly a window later: a new command
  EXPECT_EQ(late.advance(6.1), 1u);
  ASSERT_EQ(late.decisions.size(), 2u);
  EXPECT_EQ(late.decisions[1].action, "left");
}

// --- bad and unknown input -----------------------------------------------------------------

TEST(FusionInput, RejectedAndWeakInputsAreIgnored) {
  Core r;
  r.speech(said("forward", 0.8), 0.0);
  f::GestureInput rejected = waved("side_boxing", 0.9);
  rejected.rejected = true;
  rejected.reason = "too far from every template";
  EXPECT_EQ(r.gesture(rejected, 0.5), 0u);
  EXPECT_TRUE(r.noted("gesture rejected (too far from every template)"));
  EXPECT_EQ(r.gesture(waved("side_boxing", 0.29), 1.0), 0u);  // below min_confidence 0.3
  EXPECT_EQ(r.gesture(waved("side_boxing", kNaN), 1.1), 0u);
  EXPECT_EQ(r.speech(said("left", 0.2), 1.2), 0u);
  EXPECT_EQ(r.speech(said("left", kNaN), 1.3), 0u);
  EXPECT_EQ(r.advance(3.0), 1u);  // forward, unopposed
  EXPECT_EQ(r.decisions.at(0).action, "forward");
  EXPECT_EQ(r.decisions[0].modalities, std::vector<std::string>{"speech"});
  EXPECT_TRUE(r.noted("ignored: confidence 0.29 < 0.3"));

  EXPECT_EQ(r.speech(said("go"), 10.0), 0u);
  EXPECT_EQ(r.pointing(pointed(kNaN, 0.9), 10.5), 0u);  // never a NaN angle
  EXPECT_EQ(r.pointing(pointed(0.2, 0.1), 11.0), 0u);   // too unsure
  EXPECT_EQ(r.advance(13.0), 0u);
  EXPECT_EQ(r.decisions.size(), 1u);
}

TEST(FusionInput, BadSlotsIgnoreTheIntent) {
  Core r;
  for (const char* bad : {"nan", "inf", "-1", "2m", ""})
    EXPECT_EQ(r.speech(said("forward", 0.9, {{"distance", bad}}), 0.0), 0u) << bad;
  EXPECT_EQ(r.speech(said("right", 0.9, {{"angle", "-inf"}}), 0.0), 0u);
  EXPECT_FALSE(r.core.deadline());
  EXPECT_TRUE(r.noted("is not a finite number >= 0"));
  // Slots a command does not use are not looked at (and not forwarded).
  r.speech(said("faster", 0.9, {{"distance", "nan"}, {"room", "kitchen"}}), 1.0);
  EXPECT_EQ(r.advance(4.0), 1u);
  EXPECT_TRUE(r.decisions.at(0).slots.empty());
}

TEST(FusionInput, UnknownActionsAndLabelsAreDropped) {
  Core r;
  EXPECT_EQ(r.speech(said("navigate", 0.9, {{"room", "kitchen"}}), 0.0), 0u);
  EXPECT_TRUE(r.noted("action 'navigate' means no command here: dropped"));
  EXPECT_EQ(r.gesture(waved("jogging", 0.9), 0.5), 0u);
  EXPECT_TRUE(r.noted("gesture jogging means no command here: dropped"));
  EXPECT_FALSE(r.core.deadline());  // nothing waits for them
  EXPECT_EQ(r.advance(10.0), 0u);
  EXPECT_TRUE(r.decisions.empty());
}

TEST(FusionInput, TheConfiguredTablesDecide) {
  f::Config c = config();
  c.speech = f::parse_mapping({{"ahead", "forward"}}, "speech", false);
  c.gestures = f::parse_mapping({{"jogging", "forward"}}, "gestures", true);
  Core r(c);
  EXPECT_EQ(r.speech(said("forward", 0.9), 0.0), 0u);  // not in this table any more
  r.speech(said("ahead", 0.6), 1.0);
  EXPECT_EQ(r.gesture(waved("jogging", 0.5), 2.0), 1u);
  EXPECT_EQ(r.decisions.at(0).action, "forward");
  EXPECT_NEAR(r.decisions[0].confidence, 0.8, 1e-12);
  EXPECT_EQ(r.gesture(waved("high_arm_wave", 0.9), 3.0), 0u);  // no stop gesture in this table
}

TEST(FusionInput, TheGestureOfAPointingIsNotASecondCommand) {
  Core r;
  r.pointing(pointed(0.4, 0.9, at(100.2)), 0.0);
  f::GestureInput g = waved("forward_punch", 0.9);
  g.start_ns = at(99.0);
  g.end_ns = at(101.0);  // the segment holds the pointing
  EXPECT_EQ(r.gesture(g, 0.5), 0u);  // waits: no "go" has used the pointing yet
  EXPECT_EQ(r.speech(said("go", 0.6), 1.0), 1u);  // "go" is not outvoted by it
  EXPECT_TRUE(r.noted("pointing's own movement"));
  EXPECT_EQ(r.decisions.at(0).action, "go");
  EXPECT_FALSE(r.core.deadline());  // the gesture is gone with it
  g.start_ns = at(101.5);  // a later segment is a gesture of its own
  g.end_ns = at(103.0);
  r.gesture(g, 2.0);
  EXPECT_EQ(r.core.deadline(), at(5.0));
  f::Config c = config();
  c.pointing_suppresses_gesture = false;
  Core off(c);
  off.pointing(pointed(0.4, 0.9, at(100.2)), 0.0);
  g.start_ns = at(99.0);
  g.end_ns = at(101.0);
  off.gesture(g, 0.5);
  EXPECT_EQ(off.core.deadline(), at(3.5));
}

// Go, then a pointing (case 1): the pointing's movement, classified afterwards, is ignored at once.
// A pointing nobody says "go" to means nothing, so the movement is the gesture it was seen as:
// a horizontal arm wave holds still long enough to be a pointing too.
TEST(FusionInput, APointingsMovementIsAGestureWhenNoGoUsesThePointing) {
  Core r;
  r.speech(said("go", 0.9), 0.0);
  EXPECT_EQ(r.pointing(pointed(0.4, 0.9, at(100.5)), 1.0), 1u);
  f::GestureInput g = waved("forward_punch", 0.9);
  g.start_ns = at(100.0);
  g.end_ns = at(101.5);
  EXPECT_EQ(r.gesture(g, 1.6), 0u);
  EXPECT_TRUE(r.noted("pointing's own movement"));
  EXPECT_FALSE(r.core.deadline());

  Core wave;
  wave.pointing(pointed(-1.2, 0.9, at(100.5)), 0.0);
  f::GestureInput w = waved("horizontal_arm_wave", 1.0);
  w.start_ns = at(99.5);
  w.end_ns = at(102.0);
  EXPECT_EQ(wave.gesture(w, 1.5), 0u);
  EXPECT_EQ(wave.advance(4.5), 1u);  // its window closes with no go: executed
  EXPECT_EQ(wave.decisions.at(0).action, "left");

  Core agree;  // the same movement with the same spoken command fuses as usual
  agree.pointing(pointed(-1.2, 0.9, at(100.5)), 0.0);
  agree.gesture(w, 1.5);
  EXPECT_EQ(agree.speech(said("left", 0.8), 2.0), 1u);
  EXPECT_EQ(agree.decisions.at(0).modalities, (std::vector<std::string>{"speech", "gesture"}));
}

TEST(FusionRules, ConflictWonByGoStillWaitsForItsPointing) {
  {
    Core r;
    r.gesture(waved("forward_punch", 0.5), 0.0);
    EXPECT_EQ(r.speech(said("go", 0.9), 2.0), 0u);  // go wins, the forward is dropped
    EXPECT_EQ(r.core.deadline(), at(5.0));          // its own window, from the words
    EXPECT_EQ(r.pointing(pointed(-0.5), 4.5), 1u);
    EXPECT_EQ(r.decisions.at(0).action, "go");
    EXPECT_EQ(r.advance(10.0), 0u);
    EXPECT_EQ(r.decisions.size(), 1u);
  }
  {
    Core r;  // the gesture wins over "go"
    r.speech(said("go", 0.4), 0.0);
    EXPECT_EQ(r.gesture(waved("forward_punch", 0.9), 1.0), 1u);
    EXPECT_EQ(r.decisions.at(0).action, "forward");
    EXPECT_EQ(r.pointing(pointed(0.1), 1.5), 0u);
  }
}

TEST(FusionRules, ResetForgetsEverythingPending) {
  Core r;
  r.speech(said("forward"), 0.0);
  r.pointing(pointed(0.1), 0.0);
  r.core.reset();
  EXPECT_FALSE(r.core.deadline());
  EXPECT_EQ(r.advance(10.0), 0u);
  EXPECT_EQ(r.speech(said("go"), 10.5), 0u);  // the pointing is gone too
}

// --- the plugin on the bus -----------------------------------------------------------------

struct SeenCommand {
  std::string action;
  std::map<std::string, std::string> slots;
  double confidence;
  std::vector<std::string> modalities;
  std::string source;
  std::int64_t stamp;
};

class FusionPlugin : public PluginTest {
 protected:
  void SetUp() override { load_bundled("fusion_integrator"); }

  std::unique_ptr<host::Runtime> make(const std::string& params) {
    auto rt = runtime(instance(instance_, "fusion.integrator", params,
                               {{"intent", intent_topic_}, {"gesture", gesture_topic_}, {"pointing", pointing_topic_},
                                {"direction", direction_topic_}, {"command", command_topic_}}));
    commands_ = lossless_reader<beckon_msg_Intent>(*rt, command_topic_, BECKON_QOS_COMMAND);
    return rt;
  }

  void connect(host::Runtime& rt) {
    const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
    intents_ =
        std::make_unique<TestWriter<beckon_msg_Intent>>(rt.participant(), intent_topic_, q.get());
    gestures_ =
        std::make_unique<TestWriter<beckon_msg_Gesture>>(rt.participant(), gesture_topic_, q.get());
    pointings_ = std::make_unique<TestWriter<beckon_msg_Pointing>>(rt.participant(),
                                                                   pointing_topic_, q.get());
    ASSERT_TRUE(intents_->ok() && gestures_->ok() && pointings_->ok());
    ASSERT_TRUE(intents_->wait_for_readers(1) && gestures_->wait_for_readers(1) &&
                pointings_->wait_for_readers(1));
  }

  // Spins `seconds` of replay time, collecting commands.
  void run(host::Runtime& rt, double seconds) {
    rt.spin(seconds);
    for (int i = 0; i < 5; ++i) {
      rt.spin(0);
      commands_->take([&](const beckon_msg_Intent& m) {
        SeenCommand c{std::string(str(m.action)),
                      {},
                      m.confidence,
                      strings_of(m.modalities),
                      std::string(str(m.source)),
                      stamp_ns(m.header)};
        for (const auto& [k, v] : slots_of(m.slots)) c.slots[k] = v;
        seen_.push_back(std::move(c));
      });
    }
  }

  void say(const std::string& action, double confidence, const Slots& slots = {}) {
    Sample<beckon_msg_Intent> i = make_intent(action, confidence);
    assign(i->slots, slots);
    assign(i->modalities, std::vector<std::string>{"speech"});
    ASSERT_TRUE(intents_->write(*i));
  }
  void wave(const std::string& label, double confidence) {
    Sample<beckon_msg_Gesture> g;
    assign(g->header.frame_id_, "");
    assign(g->label, label);
    assign(g->body_id, "1");
    assign(g->reason, "");
    assign(g->clip_id, "");
    assign(g->expected, "");
    assign(g->source, "unit-test");
    g->confidence = confidence;
    ASSERT_TRUE(gestures_->write(*g));
  }
  void point(double angle) {
    Sample<beckon_msg_Pointing> p;
    assign(p->header.frame_id_, "kinect");
    assign(p->body_id, "1");
    assign(p->hand, "right");
    assign(p->source, "unit-test");
    p->angle = angle;
    p->confidence = 1.0;
    p->ray.x_ = 1.0;
    ASSERT_TRUE(pointings_->write(*p));
  }

  host::InstanceStatus status_of(host::Runtime& rt) const {
    for (const auto& s : rt.status())
      if (s.name == instance_) return s;
    ADD_FAILURE() << "no instance " << instance_;
    return {};
  }

  const std::string instance_ = "fusion_" + std::to_string(getpid());
  const std::string intent_topic_ = unique_topic("intent");
  const std::string gesture_topic_ = unique_topic("gesture");
  const std::string pointing_topic_ = unique_topic("pointing");
  const std::string direction_topic_ = unique_topic("sound_direction");
  const std::string command_topic_ = unique_topic("command");
  std::unique_ptr<TestWriter<beckon_msg_Intent>> intents_;
  std::unique_ptr<TestWriter<beckon_msg_Gesture>> gestures_;
  std::unique_ptr<TestWriter<beckon_msg_Pointing>> pointings_;
  std::unique_ptr<TestReader<beckon_msg_Intent>> commands_;
  std::vector<SeenCommand> seen_;
};

TEST_F(FusionPlugin, FusesSpeechGestureAndPointingOnTheBusWithTheHostClock) {
  auto rt = make("{window: 3, gestures: {high_arm_wave: stop, jogging: forward}}");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  connect(*rt);
  const std::int64_t t0 = rt->clock().now_ns();

  // A lone spoken command: nothing for 3 s of host time, then the command.
  say("forward", 0.8, {{"distance", "1.5"}});
  run(*rt, 2.9);
  EXPECT_TRUE(seen_.empty());
  run(*rt, 0.2);
  ASSERT_EQ(seen_.size(), 1u);
  EXPECT_EQ(seen_[0].action, "forward");
  EXPECT_EQ(seen_[0].slots, (std::map<std::string, std::string>{{"distance", "1.5"}}));
  EXPECT_DOUBLE_EQ(seen_[0].confidence, 0.8);
  EXPECT_EQ(seen_[0].modalities, std::vector<std::string>{"speech"});
  EXPECT_EQ(seen_[0].source, instance_);
  EXPECT_NEAR(static_cast<double>(seen_[0].stamp - t0) * 1e-9, 3.0, 0.01);

  // The configured gesture table: jogging means forward here, and agrees with the words.
  say("forward", 0.6);
  run(*rt, 0.5);
  wave("jogging", 0.5);
  run(*rt, 0.01);
  ASSERT_EQ(seen_.size(), 2u);
  EXPECT_NEAR(seen_[1].confidence, 0.8, 1e-12);
  EXPECT_EQ(seen_[1].modalities, (std::vector<std::string>{"speech", "gesture"}));

  // "Go", then a pointing 20 degrees to the right (seed 000: positive): go, turning -20.
  say("go", 0.9);
  run(*rt, 1.0);
  point(20 * kPi / 180);
  run(*rt, 0.01);
  ASSERT_EQ(seen_.size(), 3u);
  EXPECT_EQ(seen_[2].action, "go");
  EXPECT_EQ(seen_[2].slots.at("angle"), "-20");
  EXPECT_EQ(seen_[2].modalities, (std::vector<std::string>{"speech", "pointing"}));

  // Stop from a gesture: at once, and the pending command never comes.
  say("left", 0.9);
  run(*rt, 0.5);
  const std::int64_t stop_sent = rt->clock().now_ns();
  wave("high_arm_wave", 0.7);
  run(*rt, 0.01);
  ASSERT_EQ(seen_.size(), 4u);
  EXPECT_EQ(seen_[3].action, "stop");
  EXPECT_LT(seen_[3].stamp - stop_sent, 20'000'000);  // within the 10 ms spun, not a window
  run(*rt, 5.0);
  EXPECT_EQ(seen_.size(), 4u);

  // A gesture it has no entry for is dropped; the instance stays healthy throughout.
  wave("golf_swing", 0.9);
  run(*rt, 4.0);
  EXPECT_EQ(seen_.size(), 4u);
  const host::InstanceStatus s = status_of(*rt);
  EXPECT_EQ(s.state, host::State::active);
  EXPECT_TRUE(s.error.empty()) << s.error;
  rt->stop();
}

TEST_F(FusionPlugin, BadTablesFailConfigureNamingTheEntry) {
  auto rt = make("{speech: {forward: fly}}");
  EXPECT_FALSE(rt->start());
  const host::InstanceStatus s = status_of(*rt);
  EXPECT_NE(s.state, host::State::active);
  EXPECT_TRUE(contains(s.error, "parameter 'speech'") && contains(s.error, "'fly'")) << s.error;
  rt->stop();

  auto rt2 = make("{gestures: {draw_x: go_there}}");
  EXPECT_FALSE(rt2->start());
  EXPECT_TRUE(contains(status_of(*rt2).error, "needs speech")) << status_of(*rt2).error;
  rt2->stop();

  auto rt3 = make("{gestures: {draw_x: [stop]}}");
  EXPECT_FALSE(rt3->start());
  EXPECT_TRUE(contains(status_of(*rt3).error, "'draw_x' must map to a command name"))
      << status_of(*rt3).error;
  rt3->stop();
}

}  // namespace
}  // namespace beckon::test
