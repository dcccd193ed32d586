#include "ws_client.hpp"

#include <algorithm>
#include <deque>
#include <future>
#include <thread>
#include <utility>

// Boost 1.74's asio/awaitable.hpp uses std::exchange without including <utility> (C++20):
// <utility> is included above.
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>

namespace beckon::charlie_backend {
namespace {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

constexpr auto kConnectTimeout = std::chrono::seconds(2);
constexpr auto kHandshakeTimeout = std::chrono::seconds(2);
constexpr std::size_t kMaxIncoming = 64 * 1024;  // a robot's answer is a few bytes
// A connection that lasted this long was a real one: the next drop retries from the shortest
// delay again. A server that accepts and drops at once keeps the delay growing.
constexpr auto kStableConnection = std::chrono::seconds(1);

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(s * 1e9));
}

bool is_off(const charlie::Bytes& bytes) { return bytes == charlie::Bytes{1, 0}; }

}  // namespace

struct WsClient::Impl {
  // One connection attempt and, once open, the connection: its handlers keep it alive.
  struct Connection {
    Connection(net::io_context& ioc, std::uint64_t gen)
        : ws(net::make_strand(ioc)), generation(gen) {}
    websocket::stream<beast::tcp_stream> ws;
    std::uint64_t generation;
    beast::flat_buffer incoming;
    std::deque<charlie::Bytes> queue;
    charlie::Bytes in_flight;
    bool open = false;
    bool writing = false;
    bool ended = false;
    bool close_when_written = false;
    Clock::time_point opened;
  };

  Impl(ClientOptions o, ClientEvents e)
      : options(std::move(o)),
        events(std::move(e)),
        resolver(ioc),
        retry(ioc),
        delay_s(options.reconnect_min_s) {}

  ClientOptions options;
  ClientEvents events;
  net::io_context ioc;
  tcp::resolver resolver;
  net::steady_timer retry;
  std::thread thread;
  // Everything below is touched on the network thread only.
  std::shared_ptr<Connection> current;
  std::uint64_t generations = 0;
  double delay_s;
  bool stopping = false;
  std::promise<void> closed;
  bool closed_set = false;

  void mark_closed() {
    if (!closed_set) closed.set_value();
    closed_set = true;
  }

  void attempt() {
    if (stopping) return;
    auto c = std::make_shared<Connection>(ioc, ++generations);
    current = c;
    resolver.async_resolve(
        options.url.host, options.url.port,
        [this, c](beast::error_code ec, tcp::resolver::results_type found) {
          if (ec) return fail(c, "cannot resolve " + options.url.host, ec);
          beast::get_lowest_layer(c->ws).expires_after(kConnectTimeout);
          beast::get_lowest_layer(c->ws).async_connect(found, [this, c](beast::error_code ec2,
                                                                        const tcp::endpoint&) {
            if (ec2) return fail(c, "cannot connect", ec2);
            beast::get_lowest_layer(c->ws)
                .expires_never();  // the websocket's own timeouts from here
            websocket::stream_base::timeout timeouts{};
            timeouts.handshake_timeout = kHandshakeTimeout;
            timeouts.idle_timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                seconds(options.idle_timeout_s));
            timeouts.keep_alive_pings =
                true;  // a ping at half the idle time: a dead peer is noticed
            c->ws.set_option(timeouts);
            c->ws.read_message_max(kMaxIncoming);
            c->ws.binary(true);
            const std::string host = options.url.host.find(':') != std::string::npos
                                         ? "[" + options.url.host + "]"
                                         : options.url.host;
            c->ws.async_handshake(host + ":" + options.url.port, options.url.target,
                                  [this, c](beast::error_code ec3) {
                                    if (ec3) return fail(c, "WebSocket handshake failed", ec3);
                                    opened(c);
                                  });
          });
        });
  }

  void opened(const std::shared_ptr<Connection>& c) {
    if (stopping || c->ended) return;
    c->open = true;
    c->opened = Clock::now();
    c->queue.push_front(options.greeting);  // OFF before anything else: never resume silently
    events.connected(c->generation);
    write_next(c);
    read_next(c);
  }

  void read_next(const std::shared_ptr<Connection>& c) {
    c->ws.async_read(c->incoming, [this, c](beast::error_code ec, std::size_t) {
      if (ec)
        return fail(
            c,
            ec == websocket::error::closed ? "the robot closed the connection" : "connection lost",
            ec);
      const bool text = c->ws.got_text();
      std::string data = beast::buffers_to_string(c->incoming.data());
      c->incoming.consume(c->incoming.size());
      events.received(text, data);
      read_next(c);
    });
  }

  void enqueue(const std::shared_ptr<Connection>& c, charlie::Bytes bytes) {
    if (c->queue.size() >= options.max_queue) {
      if (!is_off(bytes)) {
        events.warning("outgoing queue full (" + std::to_string(c->queue.size()) +
                       " messages): dropped a message");
        return;
      }
      // OFF overrides everything still waiting: nothing queued before it should run after it.
      events.warning("outgoing queue full: " + std::to_string(c->queue.size()) +
                     " waiting messages dropped for OFF");
      c->queue.clear();
    }
    c->queue.push_back(std::move(bytes));
    if (!c->writing) write_next(c);
  }

  void write_next(const std::shared_ptr<Connection>& c) {
    if (c->ended) return;
    if (c->queue.empty()) {
      c->writing = false;
      if (c->close_when_written) close(c);
      return;
    }
    c->writing = true;
    c->in_flight = std::move(c->queue.front());
    c->queue.pop_front();
    c->ws.async_write(net::buffer(c->in_flight), [this, c](beast::error_code ec, std::size_t) {
      if (ec) return fail(c, "cannot send", ec);
      write_next(c);
    });
  }

  void close(const std::shared_ptr<Connection>& c) {
    c->close_when_written = false;
    c->ws.async_close(websocket::close_code::normal, [this, c](beast::error_code) {
      end(c);
      mark_closed();
    });
  }

  void end(const std::shared_ptr<Connection>& c) {
    c->ended = true;
    beast::error_code ignored;
    beast::get_lowest_layer(c->ws).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(c->ws).close();
    if (current == c) current.reset();
  }

  void fail(const std::shared_ptr<Connection>& c, const std::string& what,
            const beast::error_code& ec) {
    if (c->ended) return;
    const bool was_open = c->open;
    end(c);
    if (stopping) return mark_closed();
    if (was_open && Clock::now() - c->opened >= kStableConnection)
      delay_s = options.reconnect_min_s;
    const double wait_s = delay_s;
    delay_s = std::min(delay_s * 2, options.reconnect_max_s);
    events.disconnected(was_open, what + ": " + ec.message(), wait_s);
    retry.expires_after(std::chrono::duration_cast<Clock::duration>(seconds(wait_s)));
    retry.async_wait([this](beast::error_code timer_ec) {
      if (!timer_ec) attempt();
    });
  }

  void begin_stop(std::optional<charlie::Bytes> last) {
    stopping = true;
    retry.cancel();
    resolver.cancel();
    const std::shared_ptr<Connection> c = current;
    if (!c) return mark_closed();
    if (c->open && last) {
      c->close_when_written = true;
      enqueue(c, std::move(*last));
    } else if (c->open && !c->writing) {
      close(c);
    } else if (c->open) {
      c->close_when_written = true;
    } else {
      end(c);  // still connecting: nothing to say goodbye on
      mark_closed();
    }
  }
};

WsClient::WsClient(ClientOptions options, ClientEvents events)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(events))) {
  net::post(impl_->ioc, [impl = impl_.get()] { impl->attempt(); });
  impl_->thread = std::thread([impl = impl_.get()] {
    const auto guard = net::make_work_guard(impl->ioc);
    impl->ioc.run();
  });
}

WsClient::~WsClient() { stop(); }

void WsClient::send(std::uint64_t generation, charlie::Bytes bytes) {
  net::post(impl_->ioc, [impl = impl_.get(), generation, b = std::move(bytes)]() mutable {
    const std::shared_ptr<Impl::Connection> c = impl->current;
    if (impl->stopping) return;
    if (!c || !c->open || c->generation != generation) {
      impl->events.warning("not sent (the connection it was meant for is gone): " +
                           std::to_string(b.size()) + " bytes");
      return;
    }
    impl->enqueue(c, std::move(b));
  });
}

void WsClient::stop(std::optional<charlie::Bytes> last, std::chrono::milliseconds grace) {
  if (!impl_ || !impl_->thread.joinable()) return;
  std::future<void> closed = impl_->closed.get_future();
  net::post(impl_->ioc, [impl = impl_.get(), l = std::move(last)]() mutable {
    impl->begin_stop(std::move(l));
  });
  closed.wait_for(grace);
  impl_->ioc.stop();
  impl_->thread.join();
}

}  // namespace beckon::charlie_backend
