// A ws:// URL as backend.charlie connects to it. wss:// is refused: Charlie's server speaks plain
// WebSocket on the home network (seed 004, section 2.3), and TLS would need OpenSSL.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace beckon::charlie_backend {

struct WsUrl {
  std::string host;    // "127.0.0.1", "charlie.local", "::1" (brackets removed)
  std::string port;    // "8765"; 80 when the URL names none
  std::string target;  // "/" at least
  std::string text;    // as given, for logs
};

// Throws std::invalid_argument naming what is wrong ("ws://:80/": no host).
WsUrl parse_ws_url(std::string_view url);

}  // namespace beckon::charlie_backend
