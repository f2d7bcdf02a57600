#pragma once
// WebServer: the dashboard (HTTP: the page, /api/state, /api/window; WebSocket /live) and the
// Foxglove endpoint (foxglove.websocket.v1, on a port of its own), fed by any live source.
//
// Why Boost.Beast: one C++20 library from Debian (Boost 1.74) serves HTTP and WebSocket on one
// asio event loop — one thread for every client, no C++17 island (Debian's websocketpp 0.8.2 does
// not compile as C++20) and no thread per streaming client (cpp-httplib 0.11 has no WebSocket and
// holds a pool thread per SSE stream).
//
// Threads: publish()/add_channel() may be called from any thread (a DDS listener); they queue under
// a mutex. Everything else runs on the server's one thread: every `tick_s` (1/30 s) it drains the
// queue into the RunView and to the Foxglove subscribers, then pushes one message to each dashboard
// page: the new decimated buckets and the newest joint_state's stamp, and every `state_s` the
// state (the page draws on arrival: sample-to-screen ≈ pacing + one tick + one frame).
//
// Slow clients: each connection has a send-buffer limit (`client_buffer_bytes`); a message that
// would exceed it is dropped for that client only, counted (stats(), and a Foxglove status warning
// at most once a second saying how many), and the other clients are unaffected.
//
// Read-only: the page and the Foxglove endpoint only receive; HTTP methods other than GET/HEAD are
// refused, and Foxglove operations that would publish, set parameters or call services are refused.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "live/channels.hpp"
#include "live/series.hpp"

namespace dcalnet::live {
class RunView;
}

namespace dcalnet::web {

/// A sample handed to the server without JSON (the 1 kHz topics): it feeds the page's RunView
/// through its typed handlers, and writes its JSON text only when a Foxglove client subscribes
/// to its channel (or the channel is latched for late subscribers).
class LiveSample {
 public:
  virtual ~LiveSample() = default;
  virtual void feed(live::RunView& view, double wall_s) const = 0;
  virtual void write_json(std::string& out) const = 0;
};

struct Endpoint {
  std::string host = "127.0.0.1";
  unsigned short port = 0;  ///< 0 = any free port (the server reports the one it got)
  std::string str() const;
};
/// "HOST:PORT", ":PORT" or "PORT" (host 127.0.0.1). Throws std::invalid_argument naming `what`.
Endpoint parse_endpoint(std::string_view s, const std::string& what);
bool is_loopback(const std::string& host);

struct ServerOptions {
  Endpoint http{"127.0.0.1", 8080};
  std::optional<Endpoint> foxglove = Endpoint{"127.0.0.1", 8765};
  bool allow_remote = false;                    ///< needed to bind anything but loopback
  std::size_t client_buffer_bytes = 8u << 20;   ///< per connection
  std::string name = "dcalnet";
  live::StoreOptions store;
  double tick_s = 1.0 / 30;                     ///< drain and dashboard push period [s]
  double state_s = 0.1;                         ///< state push period [s] (a multiple of tick_s)
};

struct ServerStats {
  std::uint64_t samples = 0;                  ///< published samples processed
  std::uint64_t dropped_messages = 0, dropped_bytes = 0;  ///< lost to slow clients (all clients)
  std::uint64_t foxglove_clients = 0, dashboard_clients = 0;  ///< connected now
  std::uint64_t foxglove_sent = 0;            ///< frames sent to Foxglove clients
  std::uint64_t foxglove_subscriptions = 0;   ///< current subscriptions over all Foxglove clients
  std::size_t store_bytes = 0;                ///< the series store's fixed size
};

class WebServer {
 public:
  /// Binds both endpoints (throws naming the address on failure, or when a non-loopback address
  /// is asked for without allow_remote) and starts the server thread.
  explicit WebServer(ServerOptions o);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  std::string dashboard_url() const;
  std::string foxglove_url() const;  ///< "" without a Foxglove endpoint
  unsigned short http_port() const;
  unsigned short foxglove_port() const;

  /// A channel (topic) to advertise; returns its id. Thread-safe.
  std::uint32_t add_channel(const live::ChannelInfo& c);
  /// One sample of a channel; `t_ns` stamps it for Foxglove (receive time). Thread-safe.
  void publish(std::uint32_t channel, std::uint64_t t_ns, std::string json);
  /// The same without JSON (see LiveSample). Thread-safe.
  void publish(std::uint32_t channel, std::uint64_t t_ns, std::shared_ptr<const LiveSample> sample);
  /// Runs `f` on the server thread with the page's RunView (e.g. set_torque_limit). Thread-safe.
  void with_view(std::function<void(live::RunView&)> f);
  /// Shown on the page beside the run's state (source, domains, ...). Thread-safe.
  void set_info(const nlohmann::json& info);
  /// The page's state (as /api/state serves it). Thread-safe.
  nlohmann::json state() const;
  ServerStats stats() const;
  /// Stops accepting, closes every connection and joins the thread (the destructor does too).
  void stop();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace dcalnet::web
