#include "url.hpp"

#include <algorithm>
#include <charconv>

namespace beckon::charlie_backend {

WsUrl parse_ws_url(std::string_view url) {
  const std::string given(url);
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("url '" + given + "': " + why);
  };
  constexpr std::string_view kScheme = "ws://";
  if (url.substr(0, kScheme.size()) != kScheme)
    throw bad(url.substr(0, 6) == "wss://" ? "wss:// (TLS) is not supported; use ws://"
                                           : "must start with ws://");
  std::string_view rest = url.substr(kScheme.size());
  const std::size_t slash = rest.find('/');
  const std::string_view authority = rest.substr(0, slash);
  WsUrl out;
  out.text = given;
  out.target = slash == std::string_view::npos ? "/" : std::string(rest.substr(slash));
  if (authority.find('@') != std::string_view::npos) throw bad("user info is not supported");
  std::string_view host = authority, port = "80";
  if (!authority.empty() && authority.front() == '[') {  // [::1]:8765
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) throw bad("unclosed '[' in the host");
    host = authority.substr(1, close - 1);
    const std::string_view after = authority.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') throw bad("expected ':' after ']'");
      port = after.substr(1);
    }
  } else if (const std::size_t colon = authority.rfind(':'); colon != std::string_view::npos) {
    host = authority.substr(0, colon);
    port = authority.substr(colon + 1);
  }
  if (host.empty()) throw bad("no host");
  int number = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), number);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || number < 1 ||
      number > 65535)
    throw bad("port '" + std::string(port) + "' is not 1 .. 65535");
  if (std::any_of(out.target.begin(), out.target.end(),
                  [](char c) { return c == ' ' || c < 0x20; }))
    throw bad("the path has spaces or control characters");
  out.host = std::string(host);
  out.port = std::string(port);
  return out;
}

}  // namespace beckon::charlie_backend
