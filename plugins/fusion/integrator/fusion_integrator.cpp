// fusion.integrator: seed 000's fusion centre on the bus. Speech/typed intents, gestures,
// pointings and speaker directions in; robot commands (beckon::msg::Intent in the backends'
// vocabulary) out. Every rule lives in the decision core (integrator.hpp); this file only
// converts messages, keeps one timer for the core's next deadline, logs and publishes.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include "beckon/plugin.hpp"
#include "integrator.hpp"

namespace {

namespace fusion = beckon::fusion;
using beckon::Json;

Json table(std::initializer_list<std::pair<const char*, const char*>> entries) {
  Json t = Json::object();
  for (const auto& [key, value] : entries) t[key] = Json(value);
  return t;
}

// configs/grammars/diffdrive.gram's actions, plus the go/come actions a grammar for "go there"
// and "come here" tags ({ACTION(GO)}, {ACTION(COME)}).
Json default_speech() {
  return table({{"forward", "forward"},
                {"backward", "backward"},
                {"left", "left"},
                {"right", "right"},
                {"stop", "stop"},
                {"slower", "slower"},
                {"faster", "faster"},
                {"go", "go_there"},
                {"go_there", "go_there"},
                {"come", "come_here"},
                {"come_here", "come_here"}});
}

// MSR Action3D labels of gesture.dtw's shipped database: arm gestures that the database tells
// apart well (leave-one-subject-out, `beckon eval gestures --cross-subject`: 108 of these 119
// clips give their own command), the wave for stop as in seed 000; the other 12 classes mean
// nothing.
Json default_gestures() {
  return table({{"high_arm_wave", "stop"},
                {"two_hand_wave", "stop"},
                {"forward_punch", "forward"},
                {"draw_x", "backward"},
                {"horizontal_arm_wave", "left"},
                {"side_boxing", "right"},
                {"draw_tick", "slower"},
                {"draw_circle", "faster"}});
}

std::map<std::string, std::string> string_map(const Json& json, const std::string& param) {
  std::map<std::string, std::string> out;
  for (const auto& [key, value] : beckon::json::to_object(json)) {
    if (!value.is_string())
      throw std::invalid_argument("parameter '" + param + "': '" + key +
                                  "' must map to a command name (a string)");
    out[key] = beckon::json::to_string(value);
  }
  return out;
}

}  // namespace

class FusionIntegrator : public beckon::Plugin {
 public:
  using Plugin::Plugin;

  static beckon::TypeInfo info() {
    using beckon::Param;
    using beckon::Qos;
    return {
        .name = "fusion.integrator",
        .kind = beckon::Kind::fusion,
        .version = "1.0.0",
        .description =
            "Seed 000's fusion centre: the same command from speech and gesture is executed once "
            "with "
            "a "
            "fused confidence, different ones by winner-takes-all, a lone command when its window "
            "closes; "
            "'go' + pointing becomes go, 'come here' + the speaker's direction approach; stop at "
            "once.",
        .license = "Apache-2.0",
        .params =
            {Param::real("window", 3.0,
                         "how long a command waits for the other modality or its direction")
                 .range(0, 60)
                 .unit("s"),
             Param::real("min_confidence", 0.3,
                         "intents, gestures, pointings and directions below this are ignored")
                 .range(0, 1),
             Param::real(
                 "tie_margin", 0.05,
                 "conflicting confidences this close are broken with the gesture distribution")
                 .range(0, 1),
             Param::real("go_distance", 0.0,
                         "distance slot of 'go' when speech gave none; 0 = none (backend's)")
                 .range(0, 100)
                 .unit("m"),
             Param::real("approach_distance", 0.0,
                         "distance slot of 'approach' when speech gave none; 0 = none (backend's)")
                 .range(0, 100)
                 .unit("m"),
             Param::boolean(
                 "pointing_suppresses_gesture", true,
                 "a gesture whose segment holds a pointing is that pointing, not a command"),
             Param::map("speech", default_speech(), "intent action -> command"),
             Param::map("gestures", default_gestures(),
                        "gesture label -> command (not go_there/come_here)")},
        .topics = {
            beckon::reads<beckon_msg_Intent>("intent", "beckon/intent", Qos::command,
                                             "speech and typed intents (intent.grammar)"),
            beckon::reads<beckon_msg_Gesture>("gesture", "humans/bodies/gesture", Qos::command,
                                              "recognised gestures (gesture.dtw)"),
            beckon::reads<beckon_msg_Pointing>(
                "pointing", "humans/bodies/pointing", Qos::command,
                "pointing directions (gesture.pointing), for 'go there'"),
            beckon::reads<beckon_msg_SoundDirection>(
                "direction", "beckon/sound_direction", Qos::sensor,
                "speaker directions (audio.direction), for 'come here' "
                "when the intent has no speaker_azimuth"),
            beckon::writes<beckon_msg_Intent>(
                "command", "beckon/command", Qos::command,
                "robot commands: forward, backward, left, right, go, approach, "
                "stop, slower, faster")}};
  }

  void on_configure() override {
    fusion::Config c;
    c.window_s = param<double>("window");
    c.min_confidence = param<double>("min_confidence");
    c.tie_margin = param<double>("tie_margin");
    c.go_distance = param<double>("go_distance");
    c.approach_distance = param<double>("approach_distance");
    c.pointing_suppresses_gesture = param<bool>("pointing_suppresses_gesture");
    c.speech = fusion::parse_mapping(string_map(param<Json>("speech"), "speech"), "speech", false);
    c.gestures =
        fusion::parse_mapping(string_map(param<Json>("gestures"), "gestures"), "gestures", true);
    core_.emplace(std::move(c));

    command_ = publisher<beckon_msg_Intent>("command");
    subscribe<beckon_msg_Intent>("intent", [this](const beckon_msg_Intent& m) { on_intent(m); });
    subscribe<beckon_msg_Gesture>("gesture",
                                  [this](const beckon_msg_Gesture& m) { on_gesture(m); });
    subscribe<beckon_msg_Pointing>("pointing",
                                   [this](const beckon_msg_Pointing& m) { on_pointing(m); });
    subscribe<beckon_msg_SoundDirection>(
        "direction", [this](const beckon_msg_SoundDirection& m) { on_direction(m); });
    log_info("window ", core_->config().window_s, " s, ", core_->config().speech.size(),
             " speech actions, ", core_->config().gestures.size(), " gesture labels");
  }

  // Nothing decided while inactive may fire later: pending commands are dropped.
  void on_deactivate() override {
    cancel_timer();
    if (core_) core_->reset();
  }

  void on_cleanup() override {
    timer_.cancel();
    core_.reset();
  }

 private:
  void on_intent(const beckon_msg_Intent& m) {
    if (beckon::str(m.source) == name()) return;  // our own output, remapped back to us
    fusion::SpeechInput in;
    in.action = std::string(beckon::str(m.action));
    in.confidence = m.confidence;
    if (m.modalities._length > 0) in.modality = std::string(beckon::str(m.modalities._buffer[0]));
    in.slots = beckon::slots_of(m.slots);
    in.text = beckon::printable(beckon::str(m.text));
    handle(core_->speech(in, now_ns()));
  }

  void on_gesture(const beckon_msg_Gesture& m) {
    fusion::GestureInput in;
    in.label = beckon::printable(beckon::str(m.label));
    in.confidence = m.confidence;
    in.rejected = m.rejected;
    in.reason = beckon::printable(beckon::str(m.reason));
    for (std::uint32_t i = 0; i < m.distribution._length; ++i)
      in.distribution.emplace_back(std::string(beckon::str(m.distribution._buffer[i].label)),
                                   m.distribution._buffer[i].probability);
    in.start_ns = m.start_ns;
    in.end_ns = m.end_ns;
    handle(core_->gesture(in, now_ns()));
  }

  void on_pointing(const beckon_msg_Pointing& m) {
    handle(core_->pointing(fusion::PointingInput{m.angle, m.confidence, beckon::stamp_ns(m.header),
                                                 std::string(beckon::str(m.hand))},
                           now_ns()));
  }

  void on_direction(const beckon_msg_SoundDirection& m) {
    // Sensor QoS: the SDK does not check finiteness here, so count it as the command ports do.
    if (!std::isfinite(m.azimuth) || !std::isfinite(m.confidence)) {
      reject("direction", "non-finite number");
      return;
    }
    handle(core_->direction(fusion::DirectionInput{m.azimuth, m.confidence}, now_ns()));
  }

  void handle(const fusion::Output& out) {
    for (const fusion::Note& note : out.notes) {
      if (note.level == fusion::Note::Level::warn)
        log_warn(note.text);
      else if (note.level == fusion::Note::Level::info)
        log_info(note.text);
      else
        log_debug(note.text);
    }
    for (const fusion::Decision& d : out.decisions) publish(d);
    schedule();
  }

  void publish(const fusion::Decision& d) const {
    beckon::Sample<beckon_msg_Intent> intent;
    beckon::set_stamp(intent->header, now_ns(), "");
    beckon::assign(intent->action, d.action);
    beckon::assign(intent->slots, d.slots);
    intent->confidence = d.confidence;
    beckon::assign(intent->modalities, d.modalities);
    beckon::assign(intent->source, name());
    beckon::assign(intent->text, d.text);
    std::string slot_text;
    for (const auto& [key, value] : d.slots) slot_text += " " + key + "=" + value;
    log_info("command ", d.action, slot_text, " confidence ", d.confidence, ": ", d.text);
    if (!command_.publish(*intent)) log_warn("could not publish a command");
  }

  // One one-shot timer at the core's next deadline; replaced whenever the deadline moves.
  void schedule() {
    const std::optional<std::int64_t> due = core_->deadline();
    if (due == timer_due_ && (timer_.pending() || !due)) return;
    cancel_timer();
    if (!due) return;
    const std::int64_t delay = std::max<std::int64_t>(0, *due - now_ns());
    timer_due_ = due;
    timer_ = after(beckon::nanoseconds(delay), [this] {
      timer_due_.reset();
      handle(core_->advance(now_ns()));
    });
  }

  void cancel_timer() {
    timer_.cancel();
    timer_due_.reset();
  }

  std::optional<fusion::Integrator> core_;
  beckon::Publisher<beckon_msg_Intent> command_;
  beckon::Timer timer_;  // the next deadline of the core's window, when there is one
  std::optional<std::int64_t> timer_due_;
};

BECKON_PLUGIN(FusionIntegrator)
