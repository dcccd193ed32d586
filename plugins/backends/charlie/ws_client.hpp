// backend.charlie's WebSocket client: one Asio io_context on its own thread, so nothing on the
// bus side ever waits for the network. It connects to the robot, writes a greeting (OFF) before
// anything else on every new connection, sends binary messages from a bounded queue, reports
// what arrives, and reconnects with exponential backoff. Events are called on the network
// thread; the plugin hands them to its executor.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "beckon/charlie/protocol.hpp"
#include "url.hpp"

namespace beckon::charlie_backend {

struct ClientOptions {
  WsUrl url;
  double reconnect_min_s = 0.1;
  double reconnect_max_s = 2.0;
  double idle_timeout_s = 1.0;  // nothing heard (data or a ping's answer) for this long: dropped
  std::size_t max_queue = 16;   // outgoing messages waiting for the socket
  charlie::Bytes greeting;      // written first on every connection (OFF)
};

struct ClientEvents {
  // A connection is up (the greeting is queued first); generation names it for send().
  std::function<void(std::uint64_t generation)> connected;
  // A connection ended (was_open) or an attempt failed; the next attempt is in retry_in_s.
  std::function<void(bool was_open, const std::string& why, double retry_in_s)> disconnected;
  // A message from the robot: text (an answer) or binary.
  std::function<void(bool text, const std::string& data)> received;
  // Something the client did not send (queue full, connection changed).
  std::function<void(const std::string& what)> warning;
};

class WsClient {
 public:
  WsClient(ClientOptions options, ClientEvents events);
  ~WsClient();  // stop() without a last message
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  // Sends bytes on the connection `generation` (dropped, with a warning, if that one is gone).
  // Never blocks: the message is handed to the network thread.
  void send(std::uint64_t generation, charlie::Bytes bytes);
  // Writes `last` (OFF) if connected, closes the connection and ends the thread; waits at most
  // `grace` for the close, so a dead peer cannot hold up a deactivate.
  void stop(std::optional<charlie::Bytes> last = std::nullopt,
            std::chrono::milliseconds grace = std::chrono::milliseconds(500));

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace beckon::charlie_backend
