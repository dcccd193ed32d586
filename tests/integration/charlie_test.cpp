// Seed 004's Charlie across processes: backend.charlie_sim is the robot in one `beckon run`,
// backend.charlie drives it from another over a real TCP WebSocket, and intents come from
// `beckon pub` (a keep-alive at 10 Hz, as the fusion plugin republishes its command). What
// reached the robot is read from the simulator's log (every message byte for byte) and its
// odometry (`beckon echo`). The test itself also plays a raw WebSocket client (malformed
// bytes) and a server that accepts and hangs up at once (Boost.Beast, as the plugins use).
// OFF latencies are measured and printed; they are not asserted (timing on a shared machine).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <functional>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility> (C++20):
// <utility> is included above.
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

#include "support/beckon_env.hpp"

namespace beckon::itest {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// DDS domains of these tests, 210 .. 213 (see support/beckon_env.hpp for the others).
constexpr int kDomainCharlieDrive = 210;
constexpr int kDomainCharlieStale = 211;
constexpr int kDomainCharlieBadServer = 212;
constexpr int kDomainCharlieMalformed = 213;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string sim_config(const TempDir& dir, const std::string& name, int domain, int port,
                       const fs::path& scripts) {
  return dir
      .write(name, "beckon: 1\nname: robot\ndomain: " + std::to_string(domain) +
                       "\ninstances:\n  - name: robot\n    plugin: backend.charlie_sim\n    "
                       "params: {port: " +
                       std::to_string(port) + ", scripts: \"" + scripts.string() + "\"}\n")
      .string();
}

std::string backend_config(const TempDir& dir, int domain, const std::string& url,
                           const std::string& extra = "") {
  return dir
      .write(
          "backend.yaml",
          "beckon: 1\nname: base\ndomain: " + std::to_string(domain) +
              "\ninstances:\n  - name: charlie\n    plugin: backend.charlie\n    params: {url: \"" +
              url + "\"" + (extra.empty() ? "" : ", " + extra) + "}\n")
      .string();
}

// The port the simulator logged ("listening on ws://127.0.0.1:PORT/"), once it has.
std::optional<int> listening_port(Process& sim) {
  std::optional<int> port;
  wait_until(
      [&] {
        static const std::regex listening(R"(listening on ws://127\.0\.0\.1:([0-9]+)/)");
        std::smatch m;
        const std::string out = sim.out();
        if (std::regex_search(out, m, listening)) port = std::stoi(m[1]);
        return port.has_value() || !sim.running();
      },
      30);
  return port;
}

// The messages the simulator received, as it logged them ("1 5 63 191"), in order.
std::vector<std::string> received(Process& sim) {
  std::vector<std::string> out;
  static const std::regex line(R"(INFO  robot: received ([0-9 ]+?)(:| \(|$))");
  for (const std::string& l : lines(sim.out())) {
    std::smatch m;
    if (std::regex_search(l, m, line)) out.push_back(m[1]);
  }
  return out;
}

std::size_t count_of(const std::vector<std::string>& items, const std::string& item) {
  return static_cast<std::size_t>(std::count(items.begin(), items.end(), item));
}
bool last_is(Process& sim, const std::string& message) {
  const std::vector<std::string> r = received(sim);
  return !r.empty() && r.back() == message;
}
std::size_t occurrences(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos;
       at = text.find(part, at + part.size()))
    ++n;
  return n;
}

std::string intent(const std::string& action,
                   const std::vector<std::pair<std::string, std::string>>& slots = {}) {
  Json j = Json::object();
  j["action"] = action;
  Json s = Json::array();
  for (const auto& [k, v] : slots) {
    Json kv = Json::object();
    kv["key"] = k;
    kv["value"] = v;
    s.push_back(kv);
  }
  j["slots"] = s;
  return json::dump(j);
}

// An intent republished at 10 Hz until the process is killed: the fusion plugin's keep-alive.
std::unique_ptr<Process> keep_alive(const TempDir& dir, int domain,
                                    const std::string& intent_json) {
  return std::make_unique<Process>(
      beckon_argv({"pub", "beckon/command", intent_json, "--type", "beckon::msg::Intent", "--rate",
                   "10", "--domain", std::to_string(domain)}),
      dir.path());
}

// An intent said a few times, then nothing (pub waits for the backend's reader first).
void say(const TempDir& dir, int domain, const std::string& intent_json) {
  const RunResult r = beckon({"pub", "beckon/command", intent_json, "--type", "beckon::msg::Intent",
                              "--rate", "10", "--count", "3", "--domain", std::to_string(domain)},
                             dir, 30);
  EXPECT_EQ(r.exit.code, 0) << r.description;
}

std::vector<Json> odometry(Process& echo) { return json_lines(echo.out()); }
bool moved(Process& echo, double from_x, double from_y, double by) {
  for (const Json& o : odometry(echo)) {
    const double dx = number_at(o, "x").value_or(from_x) - from_x,
                 dy = number_at(o, "y").value_or(from_y) - from_y;
    if (dx * dx + dy * dy > by * by) return true;
  }
  return false;
}
std::optional<Json> last_odometry(Process& echo) {
  const std::vector<Json> all = odometry(echo);
  if (all.empty()) return std::nullopt;
  return all.back();
}

std::unique_ptr<Process> odometry_echo(const TempDir& dir, int domain) {
  return std::make_unique<Process>(
      beckon_argv({"echo", "charlie/odom", "--type", "beckon::msg::Odometry", "--timeout", "300",
                   "--domain", std::to_string(domain)}),
      dir.path());
}

TEST(Charlie, DrivesTheSimulatorOverARealWebSocket) {
  TempDir dir;
  const int domain = kDomainCharlieDrive;
  const fs::path scripts = dir / "scripts";
  auto sim = std::make_unique<Process>(
      beckon_argv({"run", sim_config(dir, "sim.yaml", domain, 0, scripts)}), dir.path());
  const std::optional<int> port = listening_port(*sim);
  ASSERT_TRUE(port) << sim->describe();
  auto odom = odometry_echo(dir, domain);
  // A long command timeout here: switching keep-alive processes leaves gaps of discovery time.
  // The stale stop at the default 0.5 s has its own test below.
  const std::string url = "ws://127.0.0.1:" + std::to_string(*port) + "/";
  auto backend = std::make_unique<Process>(
      beckon_argv({"run", backend_config(dir, domain, url, "command_timeout: 5")}), dir.path());
  const auto all = [&] { return sim->describe() + backend->describe(); };
  ASSERT_TRUE(wait_until([&] { return contains(backend->out(), "connected to " + url); }, 30))
      << all();
  ASSERT_TRUE(wait_until([&] { return !received(*sim).empty(); }, 30)) << all();
  EXPECT_EQ(received(*sim).front(), "1 0") << "OFF first on connecting\n" << all();

  // 1. Forward-left, kept alive: the bytes of Table 7 reach the robot once, and it moves.
  auto drive = keep_alive(dir, domain, intent("forward_left"));
  ASSERT_TRUE(wait_until([&] { return count_of(received(*sim), "1 5 63 191") > 0; }, 30)) << all();
  ASSERT_TRUE(wait_until([&] { return moved(*odom, 0, 0, 0.05); }, 30))
      << all() << odom->describe();
  // Keep-alives go on arriving (the backend logs nothing for them); wait for a dozen.
  wait_until([] { return false; }, 1.2);
  drive.reset();  // SIGKILL
  say(dir, domain, intent("stop"));
  ASSERT_TRUE(wait_until([&] { return last_is(*sim, "1 0"); }, 30)) << all();
  EXPECT_EQ(count_of(received(*sim), "1 5 63 191"), 1u) << "keep-alives are no new messages\n"
                                                        << all();
  EXPECT_TRUE(contains(backend->out(), "sent 5 63 191")) << all();

  // 2. Tilt within the servo's range goes out; tilt 200 is refused and never reaches the wire.
  say(dir, domain, intent("tilt", {{"degrees", "30"}}));
  ASSERT_TRUE(wait_until([&] { return count_of(received(*sim), "1 35 30") == 1; }, 30)) << all();
  say(dir, domain, intent("tilt", {{"degrees", "200"}}));
  ASSERT_TRUE(wait_until(
      [&] { return contains(backend->err(), "refusing 'tilt': degrees 200 is outside 0 .. 135"); },
      30))
      << all();
  say(dir, domain,
      intent("tilt", {{"degrees", "31"}}));  // a marker: everything before it has arrived
  ASSERT_TRUE(wait_until([&] { return count_of(received(*sim), "1 35 31") == 1; }, 30)) << all();
  for (const std::string& r : received(*sim))
    EXPECT_EQ(r.find("35 200"), std::string::npos) << all();
  EXPECT_FALSE(contains(sim->err(), "malformed")) << all();

  // 3. A script saved to slot 7, then run: its commands drive the robot.
  const std::string code =
      "# forward with the camera level\nexecuteCommand(35, 60)\nexecuteCommand(1, 191)\n";
  say(dir, domain, intent("save_script", {{"slot", "7"}, {"code", code}}));
  ASSERT_TRUE(wait_until([&] { return contains(sim->out(), "script 7 saved to"); }, 30)) << all();
  EXPECT_EQ(read_file(scripts / "slot-007.py"), code);
  const auto before_script = last_odometry(*odom);
  ASSERT_TRUE(before_script) << odom->describe();
  auto run_script = keep_alive(dir, domain, intent("run_script", {{"slot", "7"}}));
  ASSERT_TRUE(wait_until(
      [&] { return contains(sim->out(), "ran script 7 (2 commands: 35 60; 1 191)"); }, 30))
      << all();
  ASSERT_TRUE(wait_until(
      [&] {
        return moved(*odom, *number_at(*before_script, "x"), *number_at(*before_script, "y"), 0.05);
      },
      30))
      << all();
  run_script.reset();
  EXPECT_EQ(count_of(received(*sim), "51 7"), 1u) << all();

  // 4. A read: the robot answers as text and the backend reports the answer.
  say(dir, domain, intent("read_distance"));
  ASSERT_TRUE(wait_until([&] { return contains(backend->out(), "read_distance answered -1"); }, 30))
      << all();

  // 5. The robot's server dies (SIGKILL) while it drives: the backend says so and retries with
  // a growing delay, up to reconnect_max.
  drive = keep_alive(dir, domain, intent("forward"));
  ASSERT_TRUE(wait_until([&] { return count_of(received(*sim), "1 1 191") == 1; }, 30)) << all();
  sim->send_signal(SIGKILL);
  ASSERT_TRUE(sim->wait(10));
  ASSERT_TRUE(
      wait_until([&] { return contains(backend->err(), "connection to " + url + " lost"); }, 30))
      << all();
  ASSERT_TRUE(wait_until([&] { return contains(backend->out(), "next attempt in 2.00 s"); }, 30))
      << all();
  // The first failed attempt is a warning (stderr), the retries after it info (stdout).
  const std::string log = backend->out() + backend->err();
  for (const char* delay :
       {"reconnecting in 0.10 s", "retrying in 0.20 s", "next attempt in 0.40 s",
        "next attempt in 0.80 s", "next attempt in 1.60 s"})
    EXPECT_TRUE(contains(log, delay)) << delay << "\n" << all();
  EXPECT_TRUE(backend->running()) << all();

  // The robot comes back on the same port: OFF first, and the keep-alive of the command from
  // before the drop does not start it again.
  sim = std::make_unique<Process>(
      beckon_argv({"run", sim_config(dir, "sim2.yaml", domain, *port, scripts)}), dir.path());
  ASSERT_TRUE(wait_until([&] { return !received(*sim).empty(); }, 30)) << all();
  EXPECT_EQ(received(*sim).front(), "1 0") << all();
  ASSERT_TRUE(
      wait_until([&] { return occurrences(backend->out(), "connected to " + url) == 2; }, 30))
      << all();
  ASSERT_TRUE(wait_until([&] { return contains(backend->out(), "not resuming 'forward'"); }, 30))
      << all();
  drive.reset();
  auto turn = keep_alive(dir, domain, intent("turn_left"));
  ASSERT_TRUE(wait_until([&] { return count_of(received(*sim), "1 6") == 1; }, 30)) << all();
  EXPECT_EQ(received(*sim), (std::vector<std::string>{"1 0", "1 6"}))
      << "nothing but OFF before the new command\n"
      << all();

  // 6. The backend dies (SIGKILL) while the robot turns: the simulator notices its client is gone
  // and stops the robot.
  wait_until([] { return false; }, 0.3);
  const auto killed = Clock::now();
  backend->send_signal(SIGKILL);
  ASSERT_TRUE(wait_until([&] { return contains(sim->out(), "gone"); }, 30)) << all();
  const double disconnect_s = since(killed);
  EXPECT_TRUE(contains(sim->out(), "robot stopped (it was moving)")) << all();
  std::printf(
      "[ charlie  ] disconnect: the simulator stopped the robot %.3f s after its client was killed "
      "(polled every 50 ms)\n",
      disconnect_s);
  turn.reset();
  sim->send_signal(SIGTERM);
  ASSERT_TRUE(sim->wait(20)) << all();
  EXPECT_EQ(sim->exit_status()->code, 0) << all();
}

TEST(Charlie, StopsTheRobotWhenTheSourceGoesSilentOrTheClientFreezes) {
  TempDir dir;
  const int domain = kDomainCharlieStale;
  Process sim(beckon_argv({"run", sim_config(dir, "sim.yaml", domain, 0, dir / "scripts")}),
              dir.path());
  const std::optional<int> port = listening_port(sim);
  ASSERT_TRUE(port) << sim.describe();
  const std::string url = "ws://127.0.0.1:" + std::to_string(*port) + "/";
  Process backend(beckon_argv({"run", backend_config(dir, domain, url)}),
                  dir.path());  // command_timeout 0.5
  const auto all = [&] { return sim.describe() + backend.describe(); };
  ASSERT_TRUE(wait_until([&] { return contains(backend.out(), "connected to"); }, 30)) << all();

  auto drive = keep_alive(dir, domain, intent("forward_right"));
  ASSERT_TRUE(wait_until([&] { return count_of(received(sim), "1 5 191 63") == 1; }, 30)) << all();
  wait_until([] { return false; }, 1.0);  // keep-alives hold it meanwhile
  EXPECT_TRUE(last_is(sim, "1 5 191 63")) << "stopped although kept alive\n" << all();
  const auto killed = Clock::now();
  drive.reset();  // the source dies: SIGKILL, no goodbye
  ASSERT_TRUE(wait_until([&] { return last_is(sim, "1 0"); }, 30)) << all();
  const double from_kill_s = since(killed);
  static const std::regex silent(R"(command source silent for ([0-9.]+) s)");
  std::smatch m;
  const std::string out = backend.out();
  ASSERT_TRUE(std::regex_search(out, m, silent)) << all();
  std::printf(
      "[ charlie  ] stale: OFF sent %s s after the last keep-alive (command_timeout 0.5); the "
      "robot had it "
      "%.3f s after the source was killed (polled every 50 ms)\n",
      m[1].str().c_str(), from_kill_s);

  // A frozen client (SIGSTOP: its TCP connection stays open but nothing answers the pings) is
  // dropped by the simulator's idle timeout (0.5 s), and the robot stops. Thawed, the backend
  // finds its connection gone, reconnects and sends OFF first.
  auto turn = keep_alive(dir, domain, intent("turn_right"));
  ASSERT_TRUE(wait_until([&] { return count_of(received(sim), "1 7") == 1; }, 30)) << all();
  const auto frozen = Clock::now();
  backend.send_signal(SIGSTOP);
  const bool dropped = wait_until([&] { return contains(sim.out(), "gone"); }, 30);
  const double frozen_s = since(frozen);
  backend.send_signal(SIGCONT);
  ASSERT_TRUE(dropped) << all();
  EXPECT_TRUE(contains(sim.out(), "robot stopped (it was moving)")) << all();
  std::printf(
      "[ charlie  ] frozen client: the simulator stopped the robot %.3f s after its client froze "
      "(idle_timeout 0.5 s, polled every 50 ms)\n",
      frozen_s);
  ASSERT_TRUE(
      wait_until([&] { return occurrences(backend.out(), "connected to " + url) == 2; }, 30))
      << all();
  ASSERT_TRUE(wait_until([&] { return last_is(sim, "1 0"); }, 30)) << all();
  turn.reset();
  backend.send_signal(SIGTERM);
  ASSERT_TRUE(backend.wait(20)) << all();
  EXPECT_EQ(backend.exit_status()->code, 0) << all();
  EXPECT_EQ(count_of(received(sim), "1 7"), 1u) << "the turn is not resumed after the reconnect\n"
                                                << all();
}

TEST(Charlie, AServerThatAcceptsAndHangsUpIsAClearErrorNotACrash) {
  TempDir dir;
  const int domain = kDomainCharlieBadServer;
  // A TCP server that accepts every connection and closes it at once.
  net::io_context ioc;
  tcp::acceptor acceptor(ioc, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  const int port = acceptor.local_endpoint().port();
  std::atomic<int> accepted{0};
  std::function<void()> accept = [&] {
    acceptor.async_accept([&](beast::error_code ec, tcp::socket socket) {
      if (ec) return;
      ++accepted;
      socket.close();
      accept();
    });
  };
  accept();
  std::thread server([&] { ioc.run(); });
  const std::string url = "ws://127.0.0.1:" + std::to_string(port) + "/";
  Process backend(beckon_argv({"run", backend_config(dir, domain, url)}), dir.path());
  const bool retried = wait_until([&] { return contains(backend.out(), "attempt 4 failed"); }, 30);
  ioc.stop();
  server.join();
  ASSERT_TRUE(retried) << backend.describe();
  EXPECT_GE(accepted.load(), 4);
  EXPECT_TRUE(contains(backend.err(), "cannot reach " + url + ": WebSocket handshake failed"))
      << backend.describe();
  EXPECT_TRUE(backend.running()) << backend.describe();
  backend.send_signal(SIGTERM);
  const auto e = backend.wait(20);
  ASSERT_TRUE(e) << backend.describe();
  EXPECT_EQ(e->code, 0) << backend.describe();
}

// A raw client of the simulator, with a bounded wait for answers.
class RawClient {
 public:
  explicit RawClient(int port) : ws_(ioc_) {
    tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/");
    ws_.binary(true);
  }
  void send(const std::vector<std::uint8_t>& bytes) {
    ws_.binary(true);
    ws_.write(net::buffer(bytes));
  }
  void send_text(const std::string& text) {
    ws_.text(true);
    ws_.write(net::buffer(text));
  }
  std::optional<std::string> answer(double timeout_s = 10) {
    std::optional<std::string> got;
    beast::flat_buffer buffer;
    ws_.async_read(buffer, [&](beast::error_code ec, std::size_t) {
      if (!ec) got = beast::buffers_to_string(buffer.data());
    });
    ioc_.restart();
    ioc_.run_for(std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::duration<double>(timeout_s)));
    if (!got) {  // cancel the read so the stream is not left with one pending
      beast::error_code ignored;
      ws_.next_layer().cancel(ignored);
      ioc_.restart();
      ioc_.run_for(std::chrono::milliseconds(100));
    }
    return got;
  }
  void close() { ws_.close(websocket::close_code::normal); }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
};

TEST(Charlie, TheSimulatorLogsMalformedMessagesAndKeepsServing) {
  TempDir dir;
  const int domain = kDomainCharlieMalformed;
  Process sim(beckon_argv({"run", sim_config(dir, "sim.yaml", domain, 0, dir / "scripts")}),
              dir.path());
  const std::optional<int> port = listening_port(sim);
  ASSERT_TRUE(port) << sim.describe();
  auto odom = odometry_echo(dir, domain);
  RawClient client(*port);
  client.send({3, 1});   // three commands announced; forward without its speed
  client.send({50});     // save script without a slot
  client.send({1, 99});  // an unknown command code
  client.send({51, 9});  // run an empty slot
  client.send_text("1 1 191");
  client.send({2, 15, 14});  // read distance and line: two answers, in order
  const std::optional<std::string> distance = client.answer();
  const std::optional<std::string> line = client.answer();
  ASSERT_TRUE(distance) << sim.describe();
  ASSERT_TRUE(line) << sim.describe();
  EXPECT_EQ(*distance, "-1");
  EXPECT_EQ(*line, "000000000000");
  const std::string err = sim.err();
  EXPECT_TRUE(contains(err,
                       "malformed message [3 1] ignored: byte 2: forward needs 1 parameter "
                       "byte(s); robot stays stopped"))
      << sim.describe();
  EXPECT_TRUE(contains(err, "malformed message [50] ignored: byte 1: the script slot is missing"))
      << sim.describe();
  EXPECT_TRUE(contains(err, "malformed message [1 99] ignored: byte 1: unknown command code 99"))
      << sim.describe();
  EXPECT_TRUE(contains(err, "script slot 9 is empty")) << sim.describe();
  EXPECT_TRUE(contains(err, "text message ignored")) << sim.describe();
  // The robot never moved.
  ASSERT_TRUE(wait_until([&] { return odometry(*odom).size() > 5; }, 30)) << odom->describe();
  const auto last = last_odometry(*odom);
  EXPECT_EQ(number_at(*last, "x"), 0.0) << json::dump(*last);
  EXPECT_EQ(number_at(*last, "linear"), 0.0) << json::dump(*last);

  // A second client replaces the first; the robot is stopped for it.
  client.send({1, 1, 191});
  ASSERT_TRUE(wait_until([&] { return count_of(received(sim), "1 1 191") == 1; }, 30))
      << sim.describe();
  RawClient second(*port);
  ASSERT_TRUE(wait_until([&] { return contains(sim.err(), "replaces"); }, 30)) << sim.describe();
  second.send({1, 15});
  EXPECT_EQ(second.answer(), std::optional<std::string>("-1")) << sim.describe();
  EXPECT_TRUE(sim.running()) << sim.describe();
  second.close();
  ASSERT_TRUE(wait_until([&] { return contains(sim.out(), "gone (closed)"); }, 30))
      << sim.describe();
}

}  // namespace
}  // namespace beckon::itest
