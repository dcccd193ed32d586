// backend.charlie: drives seed 004's Charlie over its WebSocket byte API (lib/charlie). Intents
// from the fusion policy become Table 7's binary messages, sent only when the command changes
// (the fusion plugin republishes its command as a keep-alive); values out of range never reach
// the wire. The robot gets OFF on deactivate and shutdown, when the command source goes silent,
// after a refused command while moving, and first thing on every (re)connection. The network
// runs on its own thread (ws_client.hpp), so the bus callbacks never wait for it.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "beckon/plugin.hpp"
#include "commander.hpp"
#include "url.hpp"
#include "ws_client.hpp"

namespace {

using beckon::charlie_backend::ClientEvents;
using beckon::charlie_backend::ClientOptions;
using beckon::charlie_backend::Commander;
using beckon::charlie_backend::SlotMap;
using beckon::charlie_backend::Step;
using beckon::charlie_backend::WsClient;

constexpr double kMaxTickS =
    0.02;  // the stale check runs at least this often (OFF <= timeout + 20 ms)

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", s);
  return text;
}

}  // namespace

class CharlieBackend : public beckon::Plugin {
 public:
  using Plugin::Plugin;
  ~CharlieBackend() override { client_.reset(); }  // joins the network thread before anything goes

  static beckon::TypeInfo info() {
    using beckon::Param;
    return {
        .name = "backend.charlie",
        .kind = beckon::Kind::backend,
        .version = "1.0.0",
        .description =
            "Drives seed 004's Charlie over its WebSocket byte API (binary messages, Table 7): "
            "stop/off, "
            "forward, forward_left, forward_right, turn_left, turn_right, tilt, save_script, "
            "run_script, "
            "read_distance, read_line; values out of range are refused before the wire; bytes are "
            "sent "
            "only when the command changes; OFF on shutdown, a silent command source, a refused "
            "command "
            "while moving and first on every reconnection (exponential backoff).",
        .license = "Apache-2.0",
        .params = {Param::string("url", "ws://127.0.0.1:8765/",
                                 "the robot's WebSocket server (ws://host:port/path)"),
                   Param::real(
                       "command_timeout", 0.5,
                       "stop a moving robot when no intent (or keep-alive) arrived for this long")
                       .range(0.05, 60)
                       .unit("s"),
                   Param::real("reconnect_min", 0.1,
                               "first delay before reconnecting; doubles each failure")
                       .range(0.01, 60)
                       .unit("s"),
                   Param::real("reconnect_max", 2.0, "longest delay between reconnection attempts")
                       .range(0.01, 600)
                       .unit("s"),
                   Param::real(
                       "idle_timeout", 1.0,
                       "the connection counts as dropped when nothing (data or a ping's answer) "
                       "arrives for this long")
                       .range(0.2, 60)
                       .unit("s"),
                   Param::integer("queue", 16, "outgoing messages that may wait for the socket")
                       .range(1, 1000)},
        .topics = {beckon::reads<beckon_msg_Intent>(
                       "command", "beckon/command", beckon::Qos::command,
                       "intents from the fusion policy (republished as keep-alives)"),
                   beckon::writes<beckon_msg_Utterance>(
                       "sent", "charlie/sent", beckon::Qos::state,
                       "the last message sent, as Table 7 writes it (\"5 63 191\")"),
                   beckon::writes<beckon_msg_Utterance>(
                       "answers", "charlie/answers", beckon::Qos::state,
                       "the robot's last answer to read_distance (cm) or read_line (12 x 0/1)")}};
  }

  void on_configure() override {
    try {
      url_ = beckon::charlie_backend::parse_ws_url(param<std::string>("url"));
    } catch (const std::invalid_argument& e) {
      throw beckon::Refused(e.what());
    }
    command_timeout_s_ = param<double>("command_timeout");
    reconnect_min_s_ = param<double>("reconnect_min");
    reconnect_max_s_ = std::max(param<double>("reconnect_max"), reconnect_min_s_);
    idle_timeout_s_ = param<double>("idle_timeout");
    max_queue_ = static_cast<std::size_t>(param<int>("queue"));
    sent_out_ = publisher<beckon_msg_Utterance>("sent");
    answers_out_ = publisher<beckon_msg_Utterance>("answers");
    subscribe<beckon_msg_Intent>("command", [this](const beckon_msg_Intent& i) { on_command(i); });
    const double tick_s = std::min(kMaxTickS, command_timeout_s_ / 4);
    tick_timer_ = every(beckon::to_nanoseconds(tick_s), [this] {
      if (client_) apply(commander_->on_tick(now_s()));
    });
  }

  void on_activate() override {
    commander_ = std::make_unique<Commander>(command_timeout_s_);
    generation_ = 0;
    failures_ = 0;
    const std::uint64_t activation = ++activation_;
    ClientOptions options{url_,
                          reconnect_min_s_,
                          reconnect_max_s_,
                          idle_timeout_s_,
                          max_queue_,
                          beckon::charlie_backend::off_message().bytes};
    // The events come on the network thread: each is handed to this instance's executor.
    ClientEvents events;
    events.connected = [this, activation](std::uint64_t generation) {
      post([this, activation, generation] {
        if (current(activation)) on_connected(generation);
      });
    };
    events.disconnected = [this, activation](bool was_open, const std::string& why,
                                             double retry_in_s) {
      post([this, activation, was_open, why, retry_in_s] {
        if (current(activation)) on_disconnected(was_open, why, retry_in_s);
      });
    };
    events.received = [this, activation](bool text, const std::string& data) {
      post([this, activation, text, data] {
        if (!current(activation)) return;
        apply(text ? commander_->on_text(data)
                   : commander_->on_binary(beckon::charlie::Bytes(data.begin(), data.end())));
      });
    };
    events.warning = [this](const std::string& what) {
      log_warn(what);
    };  // the host's log is thread-safe
    log_info("connecting to ", url_.text);
    client_ = std::make_unique<WsClient>(std::move(options), std::move(events));
  }

  void on_deactivate() override { stop_robot("deactivated"); }
  void on_shutdown() override { stop_robot("shut down"); }
  bool on_error() override {
    stop_robot("error");
    return true;
  }

 private:
  bool current(std::uint64_t activation) const { return client_ && activation == activation_; }

  // OFF if connected, then the connection is closed and the network thread ends.
  void stop_robot(const char* why) {
    if (!client_) return;
    const Step step = commander_->on_shutdown();
    std::optional<beckon::charlie::Bytes> last;
    for (const auto& message : step.send) {
      last = message.bytes;
      log_info(why, ": sent ", message.text, " (OFF)");
      publish_sent(message.text, message.bytes);
    }
    client_->stop(last);
    client_.reset();
    generation_ = 0;
  }

  void on_command(const beckon_msg_Intent& intent) {
    if (!client_) return;
    SlotMap slots;
    for (std::uint32_t i = 0; i < intent.slots._length; ++i)
      slots.emplace(beckon::str(intent.slots._buffer[i].key),
                    beckon::str(intent.slots._buffer[i].value));
    apply(commander_->on_intent(beckon::str(intent.action), slots, now_s()));
  }

  void on_connected(std::uint64_t generation) {
    generation_ = generation;
    failures_ = 0;
    commander_->on_connected(now_s());
    const auto off = beckon::charlie_backend::off_message();
    log_info("connected to ", url_.text, ": sent ", off.text,
             " (OFF first: nothing resumes by itself)");
    publish_sent(off.text, off.bytes);
  }

  void on_disconnected(bool was_open, const std::string& why, double retry_in_s) {
    generation_ = 0;
    if (was_open) {
      const bool was_moving = commander_->moving();
      commander_->on_disconnected();
      log_warn("connection to ", url_.text, " lost (", why, ")", was_moving ? " while moving" : "",
               "; reconnecting in ", seconds_text(retry_in_s), " s");
      failures_ = 0;
      return;
    }
    // A failed attempt: the first of a series is a warning, the retries that follow are info.
    ++failures_;
    if (failures_ == 1)
      log_warn("cannot reach ", url_.text, ": ", why, "; retrying in ", seconds_text(retry_in_s),
               " s");
    else
      log_info("attempt ", failures_, " failed: ", why, "; next attempt in ",
               seconds_text(retry_in_s), " s");
  }

  void apply(const Step& step) {
    for (const std::string& w : step.warnings) log_warn(w);
    for (const std::string& n : step.notes) log_info(n);
    for (const auto& message : step.send) {
      if (!client_ || generation_ == 0) {
        log_warn("not connected: ", message.text, " not sent");
        continue;
      }
      client_->send(generation_, message.bytes);
      log_info("sent ", message.text);
      publish_sent(message.text, message.bytes);
    }
    if (step.answer) publish(answers_out_, step.answer->second, {{"command", step.answer->first}});
  }

  void publish_sent(const std::string& text, const beckon::charlie::Bytes& bytes) {
    std::string listed;
    for (const std::uint8_t b : bytes) listed += (listed.empty() ? "" : " ") + std::to_string(b);
    publish(sent_out_, text, {{"bytes", listed}, {"url", url_.text}});
  }

  void publish(const beckon::Publisher<beckon_msg_Utterance>& out, const std::string& text,
               const beckon::Slots& slots) {
    beckon::Sample<beckon_msg_Utterance> u;
    beckon::set_stamp(u->header, now_ns(), "charlie");
    beckon::assign(u->text, text);
    beckon::assign(u->modality, "charlie");
    beckon::assign(u->source, name());
    beckon::assign(u->slots, slots);
    u->confidence = 1.0;
    out.publish(*u);
  }

  // Configuration.
  beckon::charlie_backend::WsUrl url_;
  double command_timeout_s_ = 0.5;
  double reconnect_min_s_ = 0.1;
  double reconnect_max_s_ = 2.0;
  double idle_timeout_s_ = 1.0;
  std::size_t max_queue_ = 16;

  // State while active.
  std::unique_ptr<Commander> commander_;
  std::uint64_t generation_ = 0;  // the open connection's, 0 when none
  std::uint64_t activation_ = 0;  // posted events of an earlier activation are ignored
  int failures_ = 0;              // connection attempts failed in a row

  beckon::Publisher<beckon_msg_Utterance> sent_out_;
  beckon::Publisher<beckon_msg_Utterance> answers_out_;
  beckon::Timer tick_timer_;
  std::unique_ptr<WsClient> client_;  // last: destroyed (and joined) first
};

BECKON_PLUGIN(CharlieBackend)
