// fusion.integrator's decision core: seed 000's primary integrator (same command from speech and
// gesture: fused; different: winner takes all; alone: executed when the window closes) and its
// complementary integrator ("go" + pointing, "come here" + speaker direction).
#include "integrator.hpp"

#include "beckon/geometry/angles.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace beckon::fusion {
namespace {


constexpr std::array<std::pair<Command, std::string_view>, 9> kNames = {{
    {Command::forward, "forward"},
    {Command::backward, "backward"},
    {Command::left, "left"},
    {Command::right, "right"},
    {Command::slower, "slower"},
    {Command::faster, "faster"},
    {Command::stop, "stop"},
    {Command::go_there, "go_there"},
    {Command::come_here, "come_here"},
}};

// Shortest decimal text of v rounded to 0.01, so angles read "30" rather than
// "29.999999999999996", and never "-0".
std::string decimal(double v) {
  double r = std::round(v * 100.0) / 100.0;
  if (r == 0) r = 0;
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), r);
  return ec == std::errc() ? std::string(buf.data(), end) : std::string("0");
}

// The whole text as a finite number; nullopt for anything else ("nan", "inf", "2m", "").
std::optional<double> number(std::string_view text) {
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v))
    return std::nullopt;
  return v;
}

// Shortest text of v as it is, for notes about rejected inputs ("nan" included).
std::string raw(double v) {
  std::array<char, 32> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return ec == std::errc() ? std::string(buf.data(), end) : std::string("?");
}

using geometry::degrees;
using geometry::wrap_degrees;

// The slot a command uses from speech: forward/backward/go/approach a distance, left/right an
// angle.
std::string_view slot_used_by(Command c) {
  switch (c) {
    case Command::forward:
    case Command::backward:
    case Command::go_there:
    case Command::come_here:
      return "distance";
    case Command::left:
    case Command::right:
      return "angle";
    default:
      return {};
  }
}

std::string side(double angle_deg) {
  return angle_deg > 0 ? "left" : angle_deg < 0 ? "right" : "ahead";
}

}  // namespace

std::string_view to_string(Command c) {
  for (const auto& [command, name] : kNames)
    if (command == c) return name;
  return "?";
}

std::optional<Command> command_named(std::string_view name) {
  for (const auto& [command, n] : kNames)
    if (n == name) return command;
  return std::nullopt;
}

bool is_complementary(Command c) { return c == Command::go_there || c == Command::come_here; }

std::map<std::string, Command> parse_mapping(const std::map<std::string, std::string>& table,
                                             std::string_view param, bool gestures) {
  std::string names;
  for (const auto& [command, name] : kNames)
    if (!gestures || !is_complementary(command))
      names += (names.empty() ? "" : ", ") + std::string(name);
  std::map<std::string, Command> out;
  for (const auto& [key, value] : table) {
    const std::string where = "parameter '" + std::string(param) + "'";
    if (key.empty()) throw std::invalid_argument(where + ": an entry has an empty name");
    const auto command = command_named(value);
    if (!command)
      throw std::invalid_argument(where + ": '" + key + "' maps to '" + value +
                                  "', which is not a command (" + names + ")");
    if (gestures && is_complementary(*command))
      throw std::invalid_argument(
          where + ": '" + key + "' maps to '" + value +
          "', which needs speech (\"go\" with a pointing, \"come here\" with the "
          "speaker's direction); gestures can mean " +
          names);
    out.emplace(key, *command);
  }
  return out;
}

void validate(const Config& c) {
  const auto in = [](double v, double lo, double hi) {
    return std::isfinite(v) && v >= lo && v <= hi;
  };
  if (!in(c.window_s, 0, 60)) throw std::invalid_argument("window must be 0..60 s");
  if (!in(c.min_confidence, 0, 1)) throw std::invalid_argument("min_confidence must be 0..1");
  if (!in(c.tie_margin, 0, 1)) throw std::invalid_argument("tie_margin must be 0..1");
  if (!in(c.go_distance, 0, 100)) throw std::invalid_argument("go_distance must be 0..100 m");
  if (!in(c.approach_distance, 0, 100))
    throw std::invalid_argument("approach_distance must be 0..100 m");
  for (const auto& [label, command] : c.gestures)
    if (is_complementary(command))
      throw std::invalid_argument("gesture '" + label + "' cannot mean " +
                                  std::string(to_string(command)) + ": that needs speech");
  if (c.speech.empty() && c.gestures.empty())
    throw std::invalid_argument(
        "parameters 'speech' and 'gestures' are both empty: nothing could be commanded");
}

Integrator::Integrator(Config config) : config_(std::move(config)) { validate(config_); }

std::int64_t Integrator::window_ns() const {
  return static_cast<std::int64_t>(std::llround(config_.window_s * 1e9));
}

// A complement that arrived less than a window before the command it completes (anything that
// arrived after it did so before the command's window closed, or the command would be gone).
bool Integrator::fresh(std::int64_t at_ns, std::int64_t command_ns) const {
  return at_ns > command_ns - window_ns();
}

std::optional<std::int64_t> Integrator::deadline() const {
  if (!speech_ && !gesture_) return std::nullopt;
  return deadline_ns_;
}

void Integrator::reset() {
  speech_.reset();
  gesture_.reset();
  pointing_.reset();
  direction_.reset();
  pointing_stamp_ns_.reset();
  last_stop_.reset();
}

Output Integrator::advance(std::int64_t now_ns) {
  Output out;
  if ((speech_ || gesture_) && now_ns >= deadline_ns_) expire(out);
  return out;
}

Output Integrator::speech(const SpeechInput& in, std::int64_t now_ns) {
  Output out = advance(now_ns);
  const std::string what = "speech '" + in.text + "'";
  // Written so that NaN fails it too.
  if (!(in.confidence >= config_.min_confidence)) {
    out.notes.push_back({Note::Level::info, what + " (" + in.action + ") ignored: confidence " +
                                                raw(in.confidence) + " < " +
                                                decimal(config_.min_confidence)});
    return out;
  }
  const auto found = config_.speech.find(in.action);
  if (found == config_.speech.end()) {
    out.notes.push_back(
        {Note::Level::info, what + ": action '" + in.action + "' means no command here: dropped"});
    return out;
  }
  Candidate c{Source::speech,
              found->second,
              in.confidence,
              now_ns,
              in.modality.empty() ? "speech" : in.modality,
              what,
              {},
              std::nullopt,
              {},
              false};
  const std::string_view used = slot_used_by(c.command);
  for (const auto& [key, value] : in.slots) {
    if (!used.empty() && key == used) {
      const auto v = number(value);
      if (!v || *v < 0) {
        out.notes.push_back({Note::Level::warn, what + " ignored: slot " + key + "='" + value +
                                                    "' is not a finite number >= 0"});
        return out;
      }
      c.slots.emplace_back(key, decimal(*v));
    } else if (key == "speaker_azimuth" && c.command == Command::come_here) {
      if (const auto v = number(value))
        c.azimuth_deg = wrap_degrees(*v);
      else
        out.notes.push_back({Note::Level::warn, what + ": slot speaker_azimuth='" + value +
                                                    "' is not a finite number: not used"});
    }
  }
  accept(std::move(c), out);
  if ((speech_ || gesture_) && now_ns >= deadline_ns_) expire(out);  // window 0: nothing waits
  return out;
}

Output Integrator::gesture(const GestureInput& in, std::int64_t now_ns) {
  Output out = advance(now_ns);
  const std::string what = "gesture " + (in.label.empty() ? std::string("(none)") : in.label);
  if (in.rejected) {
    out.notes.push_back(
        {Note::Level::info,
         "gesture rejected" + (in.reason.empty() ? "" : " (" + in.reason + ")") + ": ignored"});
    return out;
  }
  if (!(in.confidence >= config_.min_confidence)) {
    out.notes.push_back({Note::Level::info, what + " ignored: confidence " + raw(in.confidence) +
                                                " < " + decimal(config_.min_confidence)});
    return out;
  }
  const auto found = config_.gestures.find(in.label);
  if (found == config_.gestures.end()) {
    out.notes.push_back({Note::Level::info, what + " means no command here: dropped"});
    return out;
  }
  // Pointing is itself an arm movement from rest and back: gesture.dtw classifies that segment
  // too. When a "go" has used the pointing, the label is not a second command; while no go has,
  // the movement may still be meant as this gesture (a horizontal arm wave holds still long
  // enough to point), so it waits like any gesture and is dropped only if a go claims the
  // pointing within its window. A stop is never suppressed.
  const bool holds_pointing = config_.pointing_suppresses_gesture && found->second != Command::stop &&
                              pointing_stamp_ns_ && in.end_ns > in.start_ns &&
                              in.start_ns <= *pointing_stamp_ns_ && *pointing_stamp_ns_ <= in.end_ns;
  if (holds_pointing && !pointing_) {
    out.notes.push_back(
        {Note::Level::info, what + " ignored: its segment is the pointing's own movement"});
    return out;
  }
  accept(Candidate{Source::gesture,
                   found->second,
                   in.confidence,
                   now_ns,
                   "gesture",
                   what,
                   {},
                   std::nullopt,
                   in.distribution,
                   holds_pointing},
         out);
  if ((speech_ || gesture_) && now_ns >= deadline_ns_) expire(out);
  return out;
}

Output Integrator::pointing(const PointingInput& in, std::int64_t now_ns) {
  Output out = advance(now_ns);
  if (!std::isfinite(in.angle_rad) || !(in.confidence >= config_.min_confidence)) {
    out.notes.push_back({Note::Level::info, "pointing ignored: angle " + raw(in.angle_rad) +
                                                " rad, confidence " + raw(in.confidence)});
    return out;
  }
  pointing_ = Timed{in.angle_rad, in.confidence, now_ns};
  pointing_stamp_ns_ = in.stamp_ns;
  decide(out);
  return out;
}

Output Integrator::direction(const DirectionInput& in, std::int64_t now_ns) {
  Output out = advance(now_ns);
  // Directions come every few tens of ms while anyone speaks: ignored ones are not worth a note.
  if (!std::isfinite(in.azimuth_rad) || !(in.confidence >= config_.min_confidence)) return out;
  direction_ = Timed{in.azimuth_rad, in.confidence, now_ns};
  decide(out);
  return out;
}

void Integrator::accept(Candidate c, Output& out) {
  if (c.command == Command::stop) {
    stop_now(c, out);
    return;
  }
  if (last_stop_ && last_stop_->source != c.source && c.at_ns - last_stop_->at_ns < window_ns()) {
    // The other half of a conflict whose stop went out at once (rule 1 never waits): stop wins.
    // Only this one command: the person repeating it, or the stopping modality going on, is heard.
    out.notes.push_back({Note::Level::info, c.what + " (" + std::string(to_string(c.command)) +
                                                ") conflicts with the stop just forwarded: stop wins, dropped"});
    last_stop_.reset();
    return;
  }
  std::optional<Candidate>& slot = c.source == Source::speech ? speech_ : gesture_;
  if (slot) {
    // The same modality spoke again before the window closed: the earlier command is decided now,
    // as if its window had closed, so no command the person gave is lost.
    out.notes.push_back({Note::Level::info, c.what + " came while " + slot->what +
                                                " was pending: deciding that first"});
    expire(out);
  }
  if (!speech_ && !gesture_) deadline_ns_ = c.at_ns + window_ns();
  slot = std::move(c);
  decide(out);
}

void Integrator::stop_now(const Candidate& c, Output& out) {
  std::string cancelled;
  for (const auto* pending : {&speech_, &gesture_})
    if (*pending)
      cancelled += (cancelled.empty() ? "" : ", ") + (*pending)->what + " (" +
                   std::string(to_string((*pending)->command)) + ")";
  if (!cancelled.empty()) out.notes.push_back({Note::Level::info, "stop cancels " + cancelled});
  speech_.reset();
  gesture_.reset();
  pointing_.reset();
  if (last_stop_ && last_stop_->source != c.source && c.at_ns - last_stop_->at_ns < window_ns()) {
    // The other modality saying stop too is the same command: executed once.
    out.notes.push_back(
        {Note::Level::info, c.what + " confirms the stop just forwarded: not sent again"});
    return;
  }
  emit(Decision{"stop",
                {},
                c.confidence,
                {c.modality},
                "stop <- " + c.what + " (" + decimal(c.confidence) + "), at once"},
       out);
  last_stop_ = StopSeen{c.source, c.at_ns};
}

void Integrator::decide(Output& out) {
  if (speech_ && gesture_ && gesture_->pointing_movement && speech_->command == Command::go_there &&
      pointing_ && fresh(pointing_->at_ns, speech_->at_ns)) {
    out.notes.push_back({Note::Level::info, gesture_->what + " ignored: its segment is the pointing's own movement"});
    gesture_.reset();
  }
  if (speech_ && gesture_) resolve_conflict(out);
  if (speech_ && !gesture_ && is_complementary(speech_->command)) try_complement(out);
}

double Integrator::share_of(Command c, const Candidate& gesture) const {
  double p = 0;
  for (const auto& [label, probability] : gesture.distribution) {
    const auto found = config_.gestures.find(label);
    if (found != config_.gestures.end() && found->second == c && std::isfinite(probability) &&
        probability > 0)
      p += probability;
  }
  return std::min(p, 1.0);
}

Decision Integrator::primary(const Candidate& c) const {
  return Decision{std::string(to_string(c.command)), c.slots, c.confidence, {c.modality}, {}};
}

void Integrator::resolve_conflict(Output& out) {
  const Candidate s = *speech_;
  const Candidate g = *gesture_;
  const std::string both =
      s.what + " (" + decimal(s.confidence) + ") + " + g.what + " (" + decimal(g.confidence) + ")";
  if (s.command == g.command) {
    // Independent detectors that agree: the command is wrong only if both are (noisy OR).
    const double fused = 1.0 - (1.0 - s.confidence) * (1.0 - g.confidence);
    Decision d = primary(s);  // speech's slots (distance, angle) come along
    d.confidence = fused;
    d.modalities = {s.modality, g.modality};
    d.text = std::string(to_string(s.command)) + " <- " + both +
             " agree: 1-(1-s)(1-g) = " + decimal(fused);
    speech_.reset();
    gesture_.reset();
    emit(std::move(d), out);
    return;
  }
  bool speech_wins = s.confidence > g.confidence;
  std::string how = "winner takes all";
  if (std::fabs(s.confidence - g.confidence) <= config_.tie_margin) {
    // Near-tie: the gesture recogniser's own share for the spoken command is a second opinion
    // for speech (speech gives only its best sentence, so the gesture gets none).
    const double p = share_of(s.command, g);
    const double boosted = 1.0 - (1.0 - s.confidence) * (1.0 - p);
    speech_wins = boosted >= g.confidence;
    how = "near-tie, gesture share of " + std::string(to_string(s.command)) + " " + decimal(p) +
          ": 1-(1-s)(1-p) = " + decimal(boosted) + " vs " + decimal(g.confidence);
  }
  const Candidate& winner = speech_wins ? s : g;
  const Candidate& loser = speech_wins ? g : s;
  const std::string text = std::string(to_string(winner.command)) + " <- " + both + " conflict (" +
                           how + "): " + winner.what + " wins over " + loser.what + " (" +
                           std::string(to_string(loser.command)) + ")";
  gesture_.reset();
  if (speech_wins && is_complementary(s.command)) {
    // It still needs its complement; that wait starts from the spoken command.
    out.notes.push_back({Note::Level::info, text + "; waiting for its direction"});
    deadline_ns_ = s.at_ns + window_ns();
    return;
  }
  Decision d = primary(winner);
  d.text = text;
  speech_.reset();
  emit(std::move(d), out);
}

bool Integrator::try_complement(Output& out) {
  const Candidate& s = *speech_;
  Decision d;
  const std::string said = s.what + " (" + decimal(s.confidence) + ")";
  double angle_deg = 0;
  if (s.command == Command::go_there) {
    if (!pointing_ || !fresh(pointing_->at_ns, s.at_ns)) return false;
    // Seed 000's pointing angle is negative to the left; robot turns are positive to the left.
    angle_deg = wrap_degrees(-degrees(pointing_->value));
    d.action = "go";
    d.confidence = s.confidence * pointing_->confidence;
    d.modalities = {s.modality, "pointing"};
    d.text = "go there <- " + said + " x pointing " + decimal(angle_deg) + " deg " +
             side(angle_deg) + " (" + decimal(pointing_->confidence) +
             ") = " + decimal(d.confidence);
    pointing_.reset();  // one pointing answers one "go"
  } else {
    d.action = "approach";
    if (s.azimuth_deg) {
      angle_deg = *s.azimuth_deg;
      d.confidence = s.confidence;
      d.modalities = {s.modality};
      d.text = "come here <- " + said + ", speaker at " + decimal(angle_deg) + " deg (" +
               side(angle_deg) + ", from the utterance)";
    } else if (direction_ && fresh(direction_->at_ns, s.at_ns)) {
      angle_deg = wrap_degrees(degrees(direction_->value));
      d.confidence = s.confidence * direction_->confidence;
      d.modalities = {s.modality, "direction"};
      d.text = "come here <- " + said + " x speaker direction " + decimal(angle_deg) + " deg " +
               side(angle_deg) + " (" + decimal(direction_->confidence) +
               ") = " + decimal(d.confidence);
    } else {
      return false;
    }
  }
  d.slots.emplace_back("angle", decimal(angle_deg));
  const double fallback =
      s.command == Command::go_there ? config_.go_distance : config_.approach_distance;
  if (!s.slots.empty())
    d.slots.push_back(s.slots.front());  // the distance the person said
  else if (fallback > 0)
    d.slots.emplace_back("distance", decimal(fallback));
  speech_.reset();
  emit(std::move(d), out);
  return true;
}

void Integrator::expire(Output& out) {
  const std::string after = ", alone: window of " + decimal(config_.window_s) + " s closed";
  if (speech_ && gesture_) resolve_conflict(out);  // not reached: both present decide at once
  if (speech_) {
    const Candidate s = *speech_;
    speech_.reset();
    if (s.command == Command::go_there)
      out.notes.push_back({Note::Level::info, "go there <- " + s.what + ": no pointing within " +
                                                  decimal(config_.window_s) + " s: dropped"});
    else if (s.command == Command::come_here)
      out.notes.push_back({Note::Level::info, "come here <- " + s.what +
                                                  ": no speaker direction within " +
                                                  decimal(config_.window_s) + " s: dropped"});
    else {
      Decision d = primary(s);
      d.text = std::string(to_string(s.command)) + " <- " + s.what + " (" + decimal(s.confidence) +
               ")" + after;
      emit(std::move(d), out);
    }
  }
  if (gesture_) {
    const Candidate g = *gesture_;
    gesture_.reset();
    Decision d = primary(g);
    d.text = std::string(to_string(g.command)) + " <- " + g.what + " (" + decimal(g.confidence) +
             ")" + after;
    emit(std::move(d), out);
  }
}

void Integrator::emit(Decision d, Output& out) {
  if (d.action != "stop") last_stop_.reset();
  out.decisions.push_back(std::move(d));
}

}  // namespace beckon::fusion
