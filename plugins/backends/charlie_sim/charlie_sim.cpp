// backend.charlie_sim: seed 004's Charlie as its WebSocket server (lib/charlie's simulated robot).
// Each binary message is decoded with the checked decoder and applied to the robot: motors,
// edge rotation, the camera servo, reads answered as text, scripts saved to slot files and run.
// Malformed messages are logged with the byte that is wrong and change nothing. The robot stops
// when its client goes. The kinematics step on the host clock and the pose is published as
// odometry. The network runs on its own thread; the robot is shared with the step timer under a
// mutex.
#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility> (C++20):
// <utility> is included above.
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "beckon/charlie/protocol.hpp"
#include "beckon/charlie/robot.hpp"
#include "beckon/files/files.hpp"
#include "beckon/geometry/angles.hpp"
#include "beckon/plugin.hpp"
#include "beckon/text/format.hpp"

namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
namespace charlie = beckon::charlie;
using beckon::text::fixed;

constexpr std::size_t kMaxIncoming = 70 * 1024;  // a save-script message is at most 64 KiB of code
constexpr std::size_t kShownBytes = 24;          // bytes of a message listed in its log line
constexpr auto kRebindDelay = std::chrono::seconds(1);

std::string listed(const std::string& bytes) {
  std::string out;
  for (std::size_t i = 0; i < bytes.size() && i < kShownBytes; ++i)
    out += (i ? " " : "") + std::to_string(static_cast<unsigned char>(bytes[i]));
  if (bytes.size() > kShownBytes) out += " ... (" + std::to_string(bytes.size()) + " bytes)";
  return out.empty() ? "(empty)" : out;
}

std::string joined(const std::vector<charlie::Command>& commands) {
  std::string out;
  for (const charlie::Command& c : commands)
    out += (out.empty() ? "" : "; ") + charlie::to_string(c);
  return out;
}

}  // namespace

class CharlieSim : public beckon::Plugin {
 public:
  using Plugin::Plugin;
  ~CharlieSim() override { stop_server(); }

  static beckon::TypeInfo info() {
    using beckon::Param;
    const charlie::RobotSpec spec;
    return {
        .name = "backend.charlie_sim",
        .kind = beckon::Kind::backend,
        .version = "1.0.0",
        .description =
            "Simulated Charlie (seed 004) behind its WebSocket server: binary messages of the byte "
            "API "
            "(Table 7) drive its motors, edge rotation and camera servo; reads are answered as "
            "text; "
            "scripts are saved to slot files and run; malformed messages are logged and change "
            "nothing; "
            "the robot stops when its client goes; odometry is published at the step rate.",
        .license = "Apache-2.0",
        .params =
            {Param::integer("port", 8765, "TCP port to listen on; 0 = pick a free one (logged)")
                 .range(0, 65535),
             Param::string("bind", "127.0.0.1", "address to listen on (0.0.0.0: every interface)"),
             Param::real("x", 0, "start position x").range(-1e6, 1e6).unit("m"),
             Param::real("y", 0, "start position y").range(-1e6, 1e6).unit("m"),
             Param::real("yaw", 0, "start heading, counter-clockwise from +x")
                 .range(-360, 360)
                 .unit("deg"),
             Param::real("wheel_base", spec.wheel_base_m, "between the wheels")
                 .range(0.01, 10)
                 .unit("m"),
             Param::real("top_wheel_speed", spec.top_wheel_speed_m_s,
                         "a wheel with its motor at 255")
                 .range(0.001, 10)
                 .unit("m/s"),
             Param::real("turn_wheel_speed", spec.turn_wheel_speed_m_s,
                         "each wheel in an edge rotation")
                 .range(0.001, 10)
                 .unit("m/s"),
             Param::real("distance_range", spec.distance_range_m, "the distance sensor's range")
                 .range(0.01, 100)
                 .unit("m"),
             Param::path("scripts", "",
                         "folder of the script slots (slot-NNN.py); empty = a temporary folder"),
             Param::real("rate", 50, "kinematics step and odometry rate").range(1, 1000).unit("Hz"),
             Param::real(
                 "idle_timeout", 0.5,
                 "a client from which nothing (data or a ping's answer) arrives for this long is "
                 "dropped, and the robot stops")
                 .range(0.2, 600)
                 .unit("s"),
             Param::string("frame_id", "odom", "odometry frame (header.frame_id)")},
        .topics = {beckon::writes<beckon_msg_Odometry>("odom", "charlie/odom", beckon::Qos::sensor,
                                                       "planar pose and velocity, at rate")}};
  }

  void on_configure() override {
    const int port = param<int>("port");
    bind_ = param<std::string>("bind");
    beast::error_code ec;
    bind_address_ = net::ip::make_address(bind_, ec);
    if (ec) throw beckon::Refused("bind '" + bind_ + "' is not an IP address: " + ec.message());
    port_ = static_cast<unsigned short>(port);
    charlie::RobotSpec spec;
    spec.wheel_base_m = param<double>("wheel_base");
    spec.top_wheel_speed_m_s = param<double>("top_wheel_speed");
    spec.turn_wheel_speed_m_s = param<double>("turn_wheel_speed");
    spec.distance_range_m = param<double>("distance_range");
    const beckon::geometry::Pose2D start{param<double>("x"), param<double>("y"),
                                         beckon::geometry::radians(param<double>("yaw"))};
    const std::string scripts = param<std::string>("scripts");
    temp_scripts_.reset();
    std::filesystem::path folder = scripts;
    if (scripts.empty()) {
      temp_scripts_ = std::make_unique<beckon::files::TempDir>("beckon-charlie-scripts");
      folder = temp_scripts_->path();
    }
    {
      const std::lock_guard lock(mutex_);
      robot_ = std::make_unique<charlie::Robot>(spec, start);
      store_ = std::make_unique<charlie::ScriptStore>(folder);
    }
    period_s_ = 1.0 / param<double>("rate");
    idle_timeout_s_ = param<double>("idle_timeout");
    frame_id_ = param<std::string>("frame_id");
    odom_out_ = publisher<beckon_msg_Odometry>("odom");
    step_timer_ = every(beckon::to_nanoseconds(period_s_), [this] { step(); });
    log_info("scripts in ", folder.string());
  }

  void on_activate() override {
    last_step_ns_ = now_ns();
    start_server();
    publish_odometry();
  }

  void on_deactivate() override { halt("deactivated"); }
  void on_shutdown() override { halt("shut down"); }
  bool on_error() override {
    halt("error");
    return true;
  }
  void on_cleanup() override {
    const std::lock_guard lock(mutex_);
    robot_.reset();
    store_.reset();
  }

 private:
  // One client's WebSocket; its handlers keep it alive.
  struct Session {
    explicit Session(tcp::socket socket) : ws(std::move(socket)) {}
    websocket::stream<beast::tcp_stream> ws;
    std::string peer;
    beast::flat_buffer incoming;
    std::deque<std::string> answers;
    bool writing = false;
    bool ended = false;
  };

  // The network thread's state (touched on that thread only, but for start and stop).
  struct Server {
    net::io_context ioc;
    tcp::acceptor acceptor{ioc};
    net::steady_timer rebind{ioc};
    std::shared_ptr<Session> client;
    std::thread thread;
    bool bind_failed = false;
  };

  void halt(const char* why) {
    stop_server();
    const std::lock_guard lock(mutex_);
    if (!robot_) return;
    robot_->stop();
    log_info(why, ": stopped at ", pose_text());
  }

  std::string pose_text() const {  // mutex_ held
    const auto& p = robot_->pose();
    return "pose x=" + fixed(p.x, 3) + " y=" + fixed(p.y, 3) +
           " yaw=" + fixed(beckon::geometry::degrees(p.yaw), 1) + "deg";
  }

  // --- the server (network thread) ------------------------------------------------------

  void start_server() {
    server_ = std::make_unique<Server>();
    listen();
    server_->thread = std::thread([s = server_.get()] {
      const auto guard = net::make_work_guard(s->ioc);
      s->ioc.run();
    });
  }

  void stop_server() {
    if (!server_) return;
    net::post(server_->ioc, [s = server_.get()] {
      beast::error_code ignored;
      s->rebind.cancel();
      s->acceptor.close(ignored);
      if (s->client) beast::get_lowest_layer(s->client->ws).close();
      s->client.reset();
      s->ioc.stop();
    });
    server_->thread.join();
    server_.reset();
  }

  // Opens the listening socket; when the port is taken, says so and tries again every second
  // (a simulator left running elsewhere must not make this instance fail for good).
  void listen() {
    Server& s = *server_;
    beast::error_code ec;
    s.acceptor.open(bind_address_.is_v6() ? tcp::v6() : tcp::v4(), ec);
    if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) s.acceptor.bind(tcp::endpoint(bind_address_, port_), ec);
    if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
    if (ec) {
      beast::error_code ignored;
      s.acceptor.close(ignored);
      if (!s.bind_failed)
        log_error("cannot listen on ", bind_, ":", port_, ": ", ec.message(),
                  "; retrying every second");
      s.bind_failed = true;
      s.rebind.expires_after(kRebindDelay);
      s.rebind.async_wait([this](beast::error_code timer_ec) {
        if (!timer_ec) listen();
      });
      return;
    }
    s.bind_failed = false;
    const tcp::endpoint at = s.acceptor.local_endpoint();
    const std::string host =
        at.address().is_v6() ? "[" + at.address().to_string() + "]" : at.address().to_string();
    log_info("listening on ws://", host, ":", at.port(), "/");
    accept();
  }

  void accept() {
    server_->acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) {
        if (ec != net::error::operation_aborted) log_warn("accept failed: ", ec.message());
        if (server_->acceptor.is_open()) accept();
        return;
      }
      auto session = std::make_shared<Session>(std::move(socket));
      beast::error_code peer_ec;
      const tcp::endpoint peer =
          beast::get_lowest_layer(session->ws).socket().remote_endpoint(peer_ec);
      session->peer =
          peer_ec ? "?" : peer.address().to_string() + ":" + std::to_string(peer.port());
      handshake(session);
      accept();
    });
  }

  void handshake(const std::shared_ptr<Session>& session) {
    websocket::stream_base::timeout timeouts =
        websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.idle_timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        beckon::to_nanoseconds(idle_timeout_s_));
    timeouts.keep_alive_pings = true;
    session->ws.set_option(timeouts);
    session->ws.read_message_max(kMaxIncoming);
    session->ws.async_accept([this, session](beast::error_code ec) {
      if (ec) {
        log_warn("WebSocket handshake with ", session->peer, " failed: ", ec.message());
        return;
      }
      // One client at a time: the newest replaces the one before, and the robot stops first.
      if (const std::shared_ptr<Session> old = server_->client) {
        old->ended = true;
        beast::get_lowest_layer(old->ws).close();
        const std::lock_guard lock(mutex_);
        if (robot_) robot_->stop();
        log_warn("client ", session->peer, " replaces ", old->peer, ": robot stopped");
      }
      server_->client = session;
      log_info("client ", session->peer, " connected");
      read(session);
    });
  }

  void read(const std::shared_ptr<Session>& session) {
    session->ws.async_read(session->incoming, [this, session](beast::error_code ec, std::size_t) {
      if (ec) return gone(session, ec);
      const bool text = session->ws.got_text();
      const std::string data = beast::buffers_to_string(session->incoming.data());
      session->incoming.consume(session->incoming.size());
      if (text)
        log_warn("text message ignored (the byte API is binary): '", beckon::printable(data, 60),
                 "'");
      else
        for (std::string& answer : handle(data)) answer_with(session, std::move(answer));
      read(session);
    });
  }

  void gone(const std::shared_ptr<Session>& session, const beast::error_code& ec) {
    if (session->ended) return;
    session->ended = true;
    if (server_->client != session) return;
    server_->client.reset();
    const std::lock_guard lock(mutex_);
    const bool was_moving = robot_ && robot_->moving();
    if (robot_) robot_->stop();
    log_info("client ", session->peer, " gone (",
             ec == websocket::error::closed ? std::string("closed") : ec.message(),
             "): robot stopped", was_moving ? " (it was moving)" : "", " at ",
             robot_ ? pose_text() : "?");
  }

  void answer_with(const std::shared_ptr<Session>& session, std::string answer) {
    session->answers.push_back(std::move(answer));
    if (!session->writing) write_next(session);
  }

  void write_next(const std::shared_ptr<Session>& session) {
    if (session->answers.empty() || session->ended) {
      session->writing = false;
      return;
    }
    session->writing = true;
    session->ws.text(true);
    session->ws.async_write(net::buffer(session->answers.front()),
                            [this, session](beast::error_code ec, std::size_t) {
                              if (ec) return;  // the read side sees the end and stops the robot
                              session->answers.pop_front();
                              write_next(session);
                            });
  }

  // --- the byte API ---------------------------------------------------------------------

  // Decodes and applies one binary message; returns the text answers (reads), in order.
  std::vector<std::string> handle(const std::string& data) {
    const charlie::Bytes bytes(data.begin(), data.end());
    const std::lock_guard lock(mutex_);
    if (!robot_) return {};
    std::vector<std::string> answers;
    try {
      const charlie::Message message = charlie::decode(bytes);
      if (const auto* commands = std::get_if<std::vector<charlie::Command>>(&message)) {
        apply(*commands, answers);
        std::string answered;
        for (const std::string& a : answers) answered += " '" + beckon::printable(a, 40) + "'";
        log_info("received ", listed(data), answered.empty() ? "" : ": answered" + answered,
                 robot_->moving() ? "" : " (stopped at " + pose_text() + ")");
      } else if (const auto* save = std::get_if<charlie::SaveScript>(&message)) {
        store_->save(*save);
        log_info("received 50 ", static_cast<int>(save->slot), " + ", save->code.size(),
                 " bytes: script ", static_cast<int>(save->slot), " saved to ",
                 store_->file(save->slot).string());
      } else {
        run_script(std::get<charlie::RunScript>(message).slot, answers);
      }
    } catch (const charlie::ProtocolError& e) {
      log_warn("malformed message [", listed(data), "] ignored: ", e.what(), "; robot ",
               robot_->moving() ? "still moving" : "stays stopped");
    } catch (const std::exception& e) {  // a script slot that cannot be written, say
      log_warn("message [", listed(data), "] failed: ", e.what());
    }
    return answers;
  }

  void apply(const std::vector<charlie::Command>& commands,
             std::vector<std::string>& answers) {  // mutex_ held
    for (const charlie::Command& c : commands)
      if (std::optional<std::string> answer = robot_->apply(c))
        answers.push_back(std::move(*answer));
  }

  void run_script(std::uint8_t slot, std::vector<std::string>& answers) {  // mutex_ held
    const std::optional<std::string> code = store_->load(slot);
    if (!code) {
      log_warn("received 51 ", static_cast<int>(slot), ": script slot ", static_cast<int>(slot),
               " is empty");
      return;
    }
    // Every line is checked before any runs: a script broken halfway must not half-run.
    const std::vector<charlie::Command> commands = charlie::script_commands(*code);
    apply(commands, answers);
    log_info("received 51 ", static_cast<int>(slot), ": ran script ", static_cast<int>(slot), " (",
             commands.size(), " commands: ", joined(commands), ")");
  }

  // --- kinematics and odometry (executor) ----------------------------------------------

  void step() {
    const std::int64_t now = now_ns();
    // Host time between ticks, bounded so a stalled executor cannot teleport the robot.
    const double dt =
        std::clamp(static_cast<double>(now - last_step_ns_) * 1e-9, 0.0, 4 * period_s_);
    last_step_ns_ = now;
    {
      const std::lock_guard lock(mutex_);
      if (!robot_ || !server_) return;
      robot_->step(dt);
    }
    publish_odometry();
  }

  void publish_odometry() {
    beckon::Sample<beckon_msg_Odometry> odom;
    beckon::set_stamp(odom->header, now_ns(), frame_id_);
    {
      const std::lock_guard lock(mutex_);
      if (!robot_) return;
      odom->x = robot_->pose().x;
      odom->y = robot_->pose().y;
      odom->yaw = robot_->pose().yaw;
      odom->linear = robot_->linear_m_s();
      odom->angular = robot_->angular_rad_s();
    }
    odom_out_.publish(*odom);
  }

  // Configuration.
  std::string bind_;
  net::ip::address bind_address_;
  unsigned short port_ = 0;
  double period_s_ = 0.02;
  double idle_timeout_s_ = 0.5;
  std::string frame_id_;
  std::int64_t last_step_ns_ = 0;

  // The robot, shared by the network thread (messages) and the executor (steps).
  std::mutex mutex_;
  std::unique_ptr<charlie::Robot> robot_;
  std::unique_ptr<charlie::ScriptStore> store_;
  std::unique_ptr<beckon::files::TempDir> temp_scripts_;

  beckon::Publisher<beckon_msg_Odometry> odom_out_;
  beckon::Timer step_timer_;
  std::unique_ptr<Server> server_;  // while active
};

BECKON_PLUGIN(CharlieSim)
