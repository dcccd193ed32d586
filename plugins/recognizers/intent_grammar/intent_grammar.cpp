// intent.grammar: utterance text -> intent by a JSGF grammar. Typed and spoken sentences go
// through the same parser, so "go to the kitchen" gives the same intent whichever way it came.
// The grammar's tags name the action (the `action_slot` slot) and the other slots.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "beckon/grammar/grammar.hpp"
#include "beckon/plugin.hpp"

namespace {

namespace grammar = beckon::grammar;

// A GrammarError becomes one exception whose text is every file:line:column diagnostic,
// which the host shows as the instance's error.
grammar::Grammar load_grammar(const std::filesystem::path& file) {
  try {
    return grammar::Grammar::load(file);
  } catch (const grammar::GrammarError& e) {
    throw std::runtime_error("cannot load grammar: " + e.summary());
  }
}

// The utterance's speaker direction (rad, positive = left) as degrees rounded to 0.01, shortest
// text, so a fusion policy can turn towards the speaker ("come here").
std::string azimuth_text(double rad) {
  const double deg = std::round(rad * 18000.0 / 3.14159265358979323846) / 100.0;
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), deg == 0 ? 0.0 : deg);
  return ec == std::errc() ? std::string(buf.data(), end) : std::string("0");
}

}  // namespace

class IntentGrammar : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "intent.grammar",
        .kind = beckon::Kind::recognizer,
        .version = "1.0.0",
        .description =
            "Maps utterance text to an intent with a JSGF grammar: the best parse's action slot is "
            "the "
            "action, its other slots the intent's slots. Not confident enough or not in the "
            "grammar: no "
            "intent, and the robot asks again.",
        .license = "Apache-2.0",
        .params =
            {Param::path(
                 "grammar", "",
                 "JSGF grammar file; empty = the shipped movement.gram (share/beckon/grammars)"),
             Param::real("min_confidence", 0.5,
                         "utterances less confident than this are not understood")
                 .range(0, 1),
             Param::string("again_text", "Again, please.",
                           "what to say when an utterance is not understood"),
             Param::string("action_slot", "action", "the grammar slot that becomes Intent.action"),
             Param::boolean("say_when_not_understood", true,
                            "also say again_text when a sentence is not in the grammar")},
        .topics = {
            beckon::reads<beckon_msg_Utterance>("utterance", "beckon/utterance",
                                                beckon::Qos::command, "sentences to understand"),
            beckon::writes<beckon_msg_Intent>("intent", "beckon/intent", beckon::Qos::command,
                                              "one intent per understood utterance"),
            beckon::writes<std_msgs_msg_dds__String_>(
                "say", "rt/beckon/say", beckon::Qos::command,
                "what the robot should say (asks to repeat)")}};
  }

  void on_configure() override {
    grammar_.emplace(load_grammar(grammar::grammar_file_or_shipped(param<std::string>("grammar"))));
    min_confidence_ = param<double>("min_confidence");
    again_text_ = param<std::string>("again_text");
    action_slot_ = param<std::string>("action_slot");
    say_when_not_understood_ = param<bool>("say_when_not_understood");
    intent_ = publisher<beckon_msg_Intent>("intent");
    say_ = publisher<std_msgs_msg_dds__String_>("say");
    subscribe<beckon_msg_Utterance>("utterance", [this](const beckon_msg_Utterance& u) { understand(u); });
    log_info("grammar ", grammar_->name(), " with ", grammar_->public_rules().size(), " public rules");
  }

  void on_cleanup() override { grammar_.reset(); }

 private:
  void understand(const beckon_msg_Utterance& utterance) {
    const std::string_view text = beckon::str(utterance.text);
    // Written so that NaN (possible on a remapped topic without the command QoS) fails it too.
    if (!(utterance.confidence >= min_confidence_)) {
      log_info("not understood: '", beckon::printable(text), "' (confidence ", utterance.confidence, " < ",
               min_confidence_, ")");
      say(again_text_);
      return;
    }
    const grammar::Match match = grammar_->match(text);
    const grammar::Slot* action = match.matched ? match.slot(action_slot_) : nullptr;
    if (!match.matched || !action || action->value.empty()) {
      log_info(match.matched ? "no '" + action_slot_ + "' slot in the parse of: '" : "not in grammar: '",
               beckon::printable(text), "'");
      if (say_when_not_understood_) say(again_text_);
      return;
    }
    beckon::Slots slots;
    for (const grammar::Slot& slot : match.slots)
      if (slot.name != action_slot_)
        slots.emplace_back(slot.name, slot.text());
    // Only a finite direction: NaN must never reach a slot. A grammar's own slot of that name wins.
    const bool grammar_has_it = std::any_of(
        slots.begin(), slots.end(), [](const auto& s) { return s.first == "speaker_azimuth"; });
    if (utterance.has_direction && std::isfinite(utterance.direction) && !grammar_has_it)
      slots.emplace_back("speaker_azimuth", azimuth_text(utterance.direction));

    const auto intent = beckon::intent_for(utterance, action->value, slots, name(), now_ns());
    std::string slot_text;
    for (const auto& [key, value] : slots) slot_text += " " + key + "=" + value;
    log_info("intent ", action->value, slot_text, " <- '", beckon::printable(text), "' (", match.rule, ")");
    if (!intent_.publish(*intent)) log_warn("could not publish an intent");
  }

  void say(const std::string& sentence) const {
    if (sentence.empty()) return;
    beckon::Sample<std_msgs_msg_dds__String_> message;
    beckon::assign(message->data_, sentence);
    if (!say_.publish(*message)) log_warn("could not publish on 'say'");
  }

  std::optional<grammar::Grammar> grammar_;  // set in on_configure, released on cleanup
  double min_confidence_ = 0.5;
  std::string again_text_;
  std::string action_slot_;
  bool say_when_not_understood_ = true;
  beckon::Publisher<beckon_msg_Intent> intent_;
  beckon::Publisher<std_msgs_msg_dds__String_> say_;
};

BECKON_PLUGIN(IntentGrammar)
