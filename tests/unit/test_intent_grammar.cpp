// intent.grammar in a real runtime under the replay clock: typed sentences through a JSGF
// grammar become intents with the right action and slots; low confidence and sentences outside
// the grammar give no intent (and "Again, please." on the say topic); a broken grammar fails
// configure with file:line:column in the instance's error.
#include <map>
#include <vector>

#include "beckon/host/runtime.hpp"
#include "test_util.hpp"

#ifndef BECKON_BUILD_PLUGIN_DIR
#error "BECKON_BUILD_PLUGIN_DIR must be defined"
#endif

namespace beckon::test {
namespace {

using host::Runtime;
using host::State;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }
std::string uniq(const std::string& base) { return base + "_" + std::to_string(getpid()); }

// What a test sees of one intent, as plain values.
struct SeenIntent {
  std::string action;
  std::map<std::string, std::string> slots;
  double confidence = 0;
  std::vector<std::string> modalities;
  std::string source;
  std::string text;
};

// A grammar in the robot's vocabulary, with an action slot of another name to exercise
// action_slot, and a slot that is a number.
constexpr const char* kGrammar =
    "#JSGF V1.0;\n"
    "grammar robot;\n"
    "import <numbers.number>;\n"
    "<room> = kitchen {ROOM(KITCHEN)} | office {ROOM(OFFICE)};\n"
    "public <go> = go forward {DO(FORWARD)} [<number> {DISTANCE(#)} (meter | meters)]\n"
    "            | go to [the] <room> {DO(NAVIGATE)};\n"
    "public <tagless> = hello;\n";

class IntentGrammarTest : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      registry_.add_library(fs::path(BECKON_BUILD_PLUGIN_DIR) / "libbeckon_intent_grammar.so");
    } catch (const std::exception& e) {
      FAIL() << "cannot load intent.grammar: " << e.what();
    }
  }

  // One intent.grammar instance on process-unique topics; `params` is a YAML flow map body.
  std::unique_ptr<Runtime> make(const std::string& params) {
    const auto file = dir_.write("d.yaml", "beckon: 1\ndomain: " + std::to_string(BECKON_TEST_DOMAIN) +
                                               "\nclock: replay\ninstances:\n"
                                               "  - name: " + instance_ + "\n"
                                               "    plugin: intent.grammar\n"
                                               "    params: {" + params + "}\n"
                                               "    remap: {utterance: " + utterance_topic_ +
                                               ", intent: " + intent_topic_ + ", say: " + say_topic_ + "}\n");
    Runtime::Options o;
    o.log_level = BECKON_LOG_ERROR;
    auto rt = std::make_unique<Runtime>(host::load_deployment(file, registry_), o);
    // On the runtime's own participant: under the replay clock it hears no other participant.
    const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
    dds_qset_history(q.get(), DDS_HISTORY_KEEP_ALL, 0);
    intents_ = std::make_unique<TestReader<beckon_msg_Intent>>(rt->participant(), intent_topic_, q.get());
    says_ = std::make_unique<TestReader<std_msgs_msg_dds__String_>>(rt->participant(), say_topic_, q.get());
    EXPECT_TRUE(intents_->ok() && says_->ok());
    return rt;
  }

  void connect(Runtime& rt) {
    const host::QosPtr q = host::make_qos(BECKON_QOS_COMMAND);
    utterances_ = std::make_unique<TestWriter<beckon_msg_Utterance>>(rt.participant(), utterance_topic_, q.get());
    ASSERT_TRUE(utterances_->ok());
    ASSERT_TRUE(utterances_->wait_for_readers(1));
  }

  // Sends one utterance and spins until the plugin answered it on intent or say.
  void send(Runtime& rt, const std::string& text, double confidence = 1.0, const std::string& modality = "text") {
    Sample<beckon_msg_Utterance> u;
    assign(u->text, text);
    assign(u->modality, modality);
    assign(u->source, "unit-test");
    assign(u->header.frame_id_, "");
    u->confidence = confidence;
    const std::size_t before = intents_seen_.size() + says_seen_.size();
    ASSERT_TRUE(utterances_->write(*u));
    ASSERT_TRUE(wait_until([&] {
      rt.spin(0.001);
      drain();
      return intents_seen_.size() + says_seen_.size() > before;
    })) << "no answer to '" << text << "'";
  }

  void drain() {
    intents_->take([&](const beckon_msg_Intent& i) {
      SeenIntent seen{std::string(str(i.action)), {}, i.confidence, {}, std::string(str(i.source)),
                      std::string(str(i.text))};
      for (const auto& [k, v] : slots_of(i.slots)) seen.slots[k] = v;
      for (std::uint32_t m = 0; m < i.modalities._length; ++m) seen.modalities.emplace_back(str(i.modalities._buffer[m]));
      intents_seen_.push_back(std::move(seen));
    });
    says_->take([&](const std_msgs_msg_dds__String_& s) { says_seen_.emplace_back(str(s.data_)); });
  }

  host::InstanceStatus status_of(Runtime& rt) const {
    for (const auto& s : rt.status())
      if (s.name == instance_) return s;
    ADD_FAILURE() << "no instance " << instance_;
    return {};
  }

  std::string grammar_param() const { return "grammar: " + dir_.write("robot.gram", kGrammar).string(); }

  host::Registry registry_;
  TempDir dir_;
  const std::string instance_ = uniq("grammar");
  const std::string utterance_topic_ = unique_topic("utterance");
  const std::string intent_topic_ = unique_topic("intent");
  const std::string say_topic_ = unique_topic("say");
  std::unique_ptr<TestWriter<beckon_msg_Utterance>> utterances_;
  std::unique_ptr<TestReader<beckon_msg_Intent>> intents_;
  std::unique_ptr<TestReader<std_msgs_msg_dds__String_>> says_;
  std::vector<SeenIntent> intents_seen_;
  std::vector<std::string> says_seen_;
};

TEST_F(IntentGrammarTest, TypedAndSpokenSentencesGiveTheSameIntent) {
  auto rt = make(grammar_param() + ", action_slot: do");
  ASSERT_TRUE(rt->start());
  connect(*rt);
  send(*rt, "Go to the kitchen.", 0.9, "text");
  send(*rt, "go to the kitchen", 0.8, "speech");
  ASSERT_EQ(intents_seen_.size(), 2u);
  EXPECT_TRUE(says_seen_.empty());
  for (const SeenIntent& i : intents_seen_) {
    EXPECT_EQ(i.action, "navigate");
    EXPECT_EQ(i.slots, (std::map<std::string, std::string>{{"room", "kitchen"}}));  // the action slot is not a slot
    EXPECT_EQ(i.source, instance_);
  }
  EXPECT_DOUBLE_EQ(intents_seen_[0].confidence, 0.9);
  EXPECT_EQ(intents_seen_[0].modalities, std::vector<std::string>{"text"});
  EXPECT_EQ(intents_seen_[0].text, "Go to the kitchen.");
  EXPECT_DOUBLE_EQ(intents_seen_[1].confidence, 0.8);
  EXPECT_EQ(intents_seen_[1].modalities, std::vector<std::string>{"speech"});
  rt->stop();
}

TEST_F(IntentGrammarTest, SpokenNumbersBecomeDecimalSlots) {
  auto rt = make(grammar_param() + ", action_slot: do");
  ASSERT_TRUE(rt->start());
  connect(*rt);
  send(*rt, "go forward ten meters");
  send(*rt, "go forward two point five meters");
  send(*rt, "go forward");
  ASSERT_EQ(intents_seen_.size(), 3u);
  EXPECT_EQ(intents_seen_[0].action, "forward");
  EXPECT_EQ(intents_seen_[0].slots, (std::map<std::string, std::string>{{"distance", "10"}}));
  EXPECT_EQ(intents_seen_[1].slots, (std::map<std::string, std::string>{{"distance", "2.5"}}));
  EXPECT_TRUE(intents_seen_[2].slots.empty());
  rt->stop();
}

TEST_F(IntentGrammarTest, DefaultGrammarIsTheShippedMovementGrammar) {
  auto rt = make("");
  ASSERT_TRUE(rt->start()) << status_of(*rt).error;
  connect(*rt);
  send(*rt, "go forward ten meters");
  ASSERT_EQ(intents_seen_.size(), 1u);
  EXPECT_EQ(intents_seen_[0].action, "move");
  EXPECT_EQ(intents_seen_[0].slots.at("distance"), "10");
  EXPECT_EQ(intents_seen_[0].slots.at("direction"), "forward");
  rt->stop();
}

TEST_F(IntentGrammarTest, LowConfidenceGivesNoIntentAndAsksAgain) {
  auto rt = make(grammar_param() + ", action_slot: do, min_confidence: 0.5");
  ASSERT_TRUE(rt->start());
  connect(*rt);
  send(*rt, "go to the kitchen", 0.3, "speech");
  EXPECT_TRUE(intents_seen_.empty());
  EXPECT_EQ(says_seen_, std::vector<std::string>{"Again, please."});
  send(*rt, "go to the kitchen", 0.5, "speech");  // the threshold itself is confident enough
  EXPECT_EQ(intents_seen_.size(), 1u);
  EXPECT_EQ(says_seen_.size(), 1u);
  rt->stop();
}

TEST_F(IntentGrammarTest, SentenceOutsideTheGrammarGivesNoIntent) {
  auto rt = make(grammar_param() + ", action_slot: do, again_text: \"Pardon?\"");
  ASSERT_TRUE(rt->start());
  connect(*rt);
  send(*rt, "make me a sandwich");
  send(*rt, "hello");  // in the grammar, but without an action slot
  EXPECT_TRUE(intents_seen_.empty());
  EXPECT_EQ(says_seen_, (std::vector<std::string>{"Pardon?", "Pardon?"}));
  rt->stop();
}

TEST_F(IntentGrammarTest, SayWhenNotUnderstoodOffStaysQuiet) {
  auto rt = make(grammar_param() + ", action_slot: do, say_when_not_understood: false");
  ASSERT_TRUE(rt->start());
  connect(*rt);
  Sample<beckon_msg_Utterance> u;
  assign(u->text, "make me a sandwich");
  assign(u->modality, "text");
  assign(u->source, "unit-test");
  assign(u->header.frame_id_, "");
  u->confidence = 1.0;
  ASSERT_TRUE(utterances_->write(*u));
  send(*rt, "go forward");  // answered: so the sandwich, sent before it, was handled by now
  ASSERT_EQ(intents_seen_.size(), 1u);
  EXPECT_EQ(intents_seen_[0].text, "go forward");
  EXPECT_TRUE(says_seen_.empty());
  rt->stop();
}

// The utterance's speaker direction becomes a speaker_azimuth slot in degrees, positive = left
// (for fusion.integrator's "come here"); without a direction there is no such slot.
TEST_F(IntentGrammarTest, SpeakerDirectionBecomesAzimuthSlotInDegrees) {
  auto rt = make(grammar_param() + ", action_slot: do");
  ASSERT_TRUE(rt->start());
  connect(*rt);
  const auto send_with = [&](bool has_direction, double direction) {
    Sample<beckon_msg_Utterance> u;
    assign(u->text, "go forward");
    assign(u->modality, "speech");
    assign(u->source, "unit-test");
    assign(u->header.frame_id_, "");
    u->confidence = 0.9;
    u->has_direction = has_direction;
    u->direction = direction;
    const std::size_t before = intents_seen_.size();
    ASSERT_TRUE(utterances_->write(*u));
    ASSERT_TRUE(wait_until([&] {
      rt->spin(0.001);
      drain();
      return intents_seen_.size() > before;
    }));
  };
  send_with(true, 0.5235987755982988);  // 30 degrees to the left
  send_with(true, -1.2);                // 68.75 degrees to the right
  send_with(false, 0.7);                // a value without has_direction is not a direction
  ASSERT_EQ(intents_seen_.size(), 3u);
  EXPECT_EQ(intents_seen_[0].slots, (std::map<std::string, std::string>{{"speaker_azimuth", "30"}}));
  EXPECT_EQ(intents_seen_[1].slots, (std::map<std::string, std::string>{{"speaker_azimuth", "-68.75"}}));
  EXPECT_TRUE(intents_seen_[2].slots.empty());
  rt->stop();
}

TEST_F(IntentGrammarTest, BadGrammarFailsConfigureWithItsPosition) {
  const std::string bad = dir_.write("bad.gram", "#JSGF V1.0;\ngrammar bad;\npublic <a> = (x;\n").string();
  auto rt = make("grammar: " + bad);
  EXPECT_FALSE(rt->start());
  const host::InstanceStatus s = status_of(*rt);
  EXPECT_NE(s.state, State::active);
  EXPECT_TRUE(contains(s.error, bad + ":3:16: error: expected ')'")) << s.error;
  rt->stop();
}

}  // namespace
}  // namespace beckon::test
