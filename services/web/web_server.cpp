#include "web/web_server.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <charconv>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "live/run_view.hpp"
#include "web/assets.hpp"
#include "web/foxglove.hpp"

namespace dcalnet::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;

std::string Endpoint::str() const { return host + ":" + std::to_string(port); }

Endpoint parse_endpoint(std::string_view s, const std::string& what) {
  Endpoint e;
  std::string_view port = s;
  if (const auto c = s.rfind(':'); c != std::string_view::npos) {
    if (c > 0) e.host = std::string(s.substr(0, c));
    port = s.substr(c + 1);
  }
  unsigned v = 0;
  const auto [p, ec] = std::from_chars(port.data(), port.data() + port.size(), v);
  if (ec != std::errc() || p != port.data() + port.size() || v > 65535 || port.empty())
    throw std::invalid_argument(what + " = '" + std::string(s) + "': expected HOST:PORT, :PORT or PORT (port 0–65535)");
  boost::system::error_code bad;
  net::ip::make_address(e.host, bad);
  if (bad) throw std::invalid_argument(what + " = '" + std::string(s) + "': '" + e.host + "' is not an IP address");
  e.port = static_cast<unsigned short>(v);
  return e;
}

bool is_loopback(const std::string& host) {
  boost::system::error_code ec;
  const auto a = net::ip::make_address(host, ec);
  return !ec && a.is_loopback();
}

namespace {

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// ---- a write-coalescing layer under the WebSocket stream ---------------------------------------
// A write per WebSocket message: a Foxglove client subscribed to every channel got ~5 000 frames/s,
// each a sendmsg (perf: the watcher's server thread's largest item). This layer takes the session's
// own bursts of frames (WsSession::write: append()) and completes beast's writes (its control
// frames) at once into a buffer; the real write of everything buffered starts at the end of a
// burst (flush(): one tick's burst of frames is one write), when kFlushBytes are buffered, or
// kFlushDelay after the first unflushed byte (beast's own control frames: pong, close). One real
// write is in flight at a time; frames stay whole and in order (each append and each beast write
// is whole frames, all on the server's one thread). The buffered bytes count
// against the connection's send-buffer limit (WsSession::send), so it is bounded like the queue.
class CoalescingStream {
  static constexpr std::size_t kFlushBytes = 256 * 1024;
  static constexpr auto kFlushDelay = std::chrono::milliseconds(2);
  struct State {
    explicit State(net::any_io_executor ex) : timer(ex) {}
    beast::tcp_stream* next = nullptr;  ///< null once the stream is gone
    std::string pending, inflight;
    bool writing = false, timer_armed = false;
    beast::error_code error;
    net::steady_timer timer;
    std::function<void()> on_flushed;  ///< teardown waiting for the buffer to drain
  };

 public:
  using next_layer_type = beast::tcp_stream;
  using executor_type = next_layer_type::executor_type;
  explicit CoalescingStream(tcp::socket s) : next_(std::move(s)), st_(std::make_shared<State>(next_.get_executor())) {
    st_->next = &next_;
  }
  ~CoalescingStream() {
    st_->next = nullptr;
    st_->timer.cancel();
  }
  CoalescingStream(const CoalescingStream&) = delete;
  CoalescingStream& operator=(const CoalescingStream&) = delete;

  executor_type get_executor() noexcept { return next_.get_executor(); }
  next_layer_type& next_layer() noexcept { return next_; }
  const next_layer_type& next_layer() const noexcept { return next_; }
  std::size_t buffered() const { return st_->pending.size() + st_->inflight.size(); }

  template <class MutableBuffers, class ReadHandler>
  auto async_read_some(const MutableBuffers& b, ReadHandler&& h) {
    return next_.async_read_some(b, std::forward<ReadHandler>(h));
  }

  template <class ConstBuffers, class WriteHandler>
  auto async_write_some(const ConstBuffers& b, WriteHandler&& h) {
    return net::async_initiate<WriteHandler, void(beast::error_code, std::size_t)>(
        [this](auto handler, const ConstBuffers& bufs) {
          const beast::error_code ec = st_->error;
          std::size_t n = 0;
          if (!ec) {
            for (auto it = net::buffer_sequence_begin(bufs); it != net::buffer_sequence_end(bufs); ++it) {
              const net::const_buffer cb(*it);
              st_->pending.append(static_cast<const char*>(cb.data()), cb.size());
              n += cb.size();
            }
            buffered_more(st_);
          }
          net::post(get_executor(), beast::bind_front_handler(std::move(handler), ec, n));
        },
        h, b);
  }

  /// Starts writing what is buffered (the connection's queue is empty: the burst is complete).
  void flush() { kick(st_); }
  /// Buffers bytes that are already whole WebSocket frames (WsSession::write); false once the
  /// connection failed.
  bool append(const std::string& bytes) {
    if (st_->error || !st_->next) return false;
    st_->pending += bytes;
    buffered_more(st_);
    return true;
  }
  /// Calls `f` once everything buffered was written (or the connection failed).
  void when_flushed(std::function<void()> f) {
    if (!st_->writing && st_->pending.empty()) return f();
    st_->on_flushed = std::move(f);
    kick(st_);
  }

 private:
  /// Bytes were added to `pending`: write now if that is a lot, else within kFlushDelay.
  static void buffered_more(const std::shared_ptr<State>& st) {
    if (st->pending.size() >= kFlushBytes) kick(st);
    else arm(st);
  }
  static void arm(const std::shared_ptr<State>& st) {
    if (st->timer_armed) return;
    st->timer_armed = true;
    st->timer.expires_after(kFlushDelay);
    st->timer.async_wait([st](beast::error_code ec) {
      st->timer_armed = false;
      if (!ec) kick(st);
    });
  }
  static void kick(const std::shared_ptr<State>& st) {
    if (st->writing || st->pending.empty() || !st->next) return;
    st->writing = true;
    st->inflight.swap(st->pending);
    st->pending.clear();
    net::async_write(*st->next, net::buffer(st->inflight), [st](beast::error_code ec, std::size_t) {
      st->writing = false;
      st->inflight.clear();
      if (ec) st->error = ec;
      else kick(st);
      if (!st->writing && st->on_flushed) std::exchange(st->on_flushed, nullptr)();
    });
  }

  beast::tcp_stream next_;
  std::shared_ptr<State> st_;
};

// WebSocket close: the buffered frames (the close frame among them) first, then the socket's teardown.
template <class TeardownHandler>
void async_teardown(beast::role_type role, CoalescingStream& s, TeardownHandler&& handler) {
  auto h = std::make_shared<std::decay_t<TeardownHandler>>(std::forward<TeardownHandler>(handler));
  s.when_flushed([role, &s, h] { beast::async_teardown(role, s.next_layer(), std::move(*h)); });
}

// ---- one WebSocket connection: a bounded send queue -------------------------------------------
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  using TextHandler = std::function<void(WsSession&, const std::string&)>;
  WsSession(tcp::socket s, std::size_t limit) : ws_(std::move(s)), limit_(limit) {}

  void start(http::request<http::string_body> req, const char* subprotocol, std::function<void(WsSession&)> on_open,
             TextHandler on_text) {
    on_text_ = std::move(on_text);
    ws_.read_message_max(1u << 20);  // client messages are small JSON operations
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    if (subprotocol) {
      std::string p = subprotocol;
      ws_.set_option(websocket::stream_base::decorator([p](websocket::response_type& res) {
        res.set(http::field::sec_websocket_protocol, p);
      }));
    }
    ws_.async_accept(req, [self = shared_from_this(), on_open = std::move(on_open)](beast::error_code ec) {
      if (ec) return;
      self->open_ = true;
      on_open(*self);
      self->read();
    });
  }

  /// Queues a message; false (and counted) if it would exceed the send-buffer limit. `force`
  /// bypasses the limit (small control messages: status, advertise).
  bool send(std::string_view data, bool binary, bool force = false) { return frame({}, data, binary, force); }
  /// A Foxglove messageData message (foxglove::message_data's bytes), framed in place: no copy of
  /// the payload but the one into the burst.
  bool send_message_data(std::uint32_t sub, std::uint64_t t_ns, std::string_view payload) {
    char head[foxglove::kMessageDataHeader];
    foxglove::message_data_header(sub, t_ns, head);
    return frame(std::string_view(head, sizeof head), payload, true, false);
  }
  void close() {
    if (!open_) return;
    write();  // what is queued goes before the close frame
    open_ = false;
    ws_.async_close(websocket::close_code::going_away, [self = shared_from_this()](beast::error_code) {});
  }
  bool open() const { return open_; }
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t dropped_bytes() const { return dropped_bytes_; }
  // per-connection protocol state
  std::map<std::uint32_t, std::uint32_t> subs;  ///< Foxglove: subscription id → channel id
  std::uint64_t reported_dropped = 0;
  double last_report = 0.0;
  std::uint64_t sent = 0;

 private:
  /// Each message is one frame of its own, framed here (RFC 6455 §5.2: FIN set, opcode text or
  /// binary, unmasked as a server's frames are, no extension negotiated) into the burst, which
  /// write() hands to the coalescing layer in one piece once the current handler (a tick's drain)
  /// is done: one beast write operation per message (its handlers, a post and a queued copy per
  /// frame) was the server thread's largest cost with a Foxglove client on every channel (~5 000
  /// messages a second). Beast's own frames (pong, close) go through the same layer between whole
  /// bursts, so frames never interleave.
  bool frame(std::string_view head, std::string_view body, bool binary, bool force) {
    if (!open_) return false;
    const std::size_t n = head.size() + body.size();
    if (!force && burst_.size() + ws_.next_layer().buffered() + n > limit_) {
      ++dropped_;
      dropped_bytes_ += n;
      return false;
    }
    const bool first = burst_.empty();
    append_frame_header(burst_, n, binary);
    burst_.append(head);
    burst_.append(body);
    ++sent;
    if (first) net::post(ws_.get_executor(), [self = shared_from_this()] { self->write(); });
    return true;
  }
  void write() {
    if (burst_.empty()) return;
    if (!open_ || !ws_.next_layer().append(burst_)) {
      open_ = false;
      burst_.clear();
      return;
    }
    burst_.clear();
    ws_.next_layer().flush();  // the burst is complete: one write for all of it
  }
  static void append_frame_header(std::string& out, std::uint64_t n, bool binary) {
    out.push_back(static_cast<char>(0x80 | (binary ? 0x2 : 0x1)));
    if (n < 126) {
      out.push_back(static_cast<char>(n));
    } else if (n <= 0xFFFF) {
      out.push_back(static_cast<char>(126));
      for (int shift = 8; shift >= 0; shift -= 8) out.push_back(static_cast<char>((n >> shift) & 0xFF));
    } else {
      out.push_back(static_cast<char>(127));
      for (int shift = 56; shift >= 0; shift -= 8) out.push_back(static_cast<char>((n >> shift) & 0xFF));
    }
  }
  void read() {
    ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) {
        self->open_ = false;
        return;
      }
      const std::string text = beast::buffers_to_string(self->in_.data());
      self->in_.consume(self->in_.size());
      if (self->on_text_) self->on_text_(*self, text);
      self->read();
    });
  }
  websocket::stream<CoalescingStream> ws_;
  beast::flat_buffer in_;
  std::string burst_;  ///< frames not yet handed to the coalescing layer
  std::size_t limit_;
  std::uint64_t dropped_ = 0, dropped_bytes_ = 0;
  bool open_ = false;
  TextHandler on_text_;
};

}  // namespace

// ---- the server ------------------------------------------------------------------------------
struct WebServer::Impl : std::enable_shared_from_this<WebServer::Impl> {
  ServerOptions o;
  net::io_context ioc{1};
  tcp::acceptor http_acc{ioc}, fox_acc{ioc};
  net::steady_timer tick_timer{ioc};
  std::thread thread;
  std::atomic<bool> stopped{false};

  // shared with the source threads
  mutable std::mutex m;
  struct Pending {
    std::uint32_t channel;
    std::uint64_t t_ns;
    std::string json;                         ///< "" until needed when `live` is set
    std::shared_ptr<const LiveSample> live;   ///< a typed sample (no JSON parse for the view)
  };
  std::vector<Pending> inbox;
  std::map<std::uint32_t, live::ChannelInfo> channels;  ///< guarded by m
  std::vector<std::uint32_t> to_advertise;              ///< guarded by m
  json info = json::object();                           ///< guarded by m
  json state_cache = json::object();                    ///< guarded by m (refreshed each tick)
  ServerStats st;                                       ///< guarded by m

  // server thread only
  live::RunView view;
  std::map<std::uint32_t, live::ChannelInfo> adv;  ///< advertised channels
  std::map<std::uint32_t, std::deque<Pending>> latched;  ///< newest samples of latched channels
  std::vector<std::shared_ptr<WsSession>> fox, dash;
  std::size_t sent_series = 0;
  double last_state_push = -1.0;
  std::uint64_t dropped_closed = 0, dropped_bytes_closed = 0, fox_sent_closed = 0;

  explicit Impl(ServerOptions opt) : o(std::move(opt)), view(o.store) {}

  void bind(tcp::acceptor& a, const Endpoint& e, const char* what) {
    if (!is_loopback(e.host) && !o.allow_remote)
      throw std::invalid_argument(std::string(what) + " address " + e.str() +
                                  " is not loopback: pass --allow-remote to serve other hosts (no authentication)");
    beast::error_code ec;
    const tcp::endpoint ep{net::ip::make_address(e.host), e.port};
    a.open(ep.protocol(), ec);
    if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
    if (!ec) a.bind(ep, ec);
    if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error(std::string("cannot listen on ") + what + " address " + e.str() + ": " + ec.message());
    if (!is_loopback(e.host))
      spdlog::warn("{} listens on {}: reachable from other hosts, without authentication", what, e.str());
  }

  void start() {
    bind(http_acc, o.http, "dashboard");
    if (o.foxglove) bind(fox_acc, *o.foxglove, "Foxglove");
    accept(http_acc, false);
    if (o.foxglove) accept(fox_acc, true);
    tick();
    thread = std::thread([self = shared_from_this()] { self->ioc.run(); });
  }

  void accept(tcp::acceptor& a, bool foxglove) {
    a.async_accept([this, &a, foxglove, self = shared_from_this()](beast::error_code ec, tcp::socket s) {
      if (ec) return;  // acceptor closed
      serve(std::move(s), foxglove);
      accept(a, foxglove);
    });
  }

  // ---- HTTP ----
  struct HttpConn {
    beast::tcp_stream stream;
    beast::flat_buffer buf;
    http::request_parser<http::string_body> parser;
    explicit HttpConn(tcp::socket s) : stream(std::move(s)) { parser.body_limit(64 * 1024); }
  };

  void serve(tcp::socket s, bool foxglove) {
    auto c = std::make_shared<HttpConn>(std::move(s));
    c->stream.expires_after(std::chrono::seconds(30));
    http::async_read(c->stream, c->buf, c->parser, [this, c, foxglove, self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return;
      auto req = c->parser.release();
      if (websocket::is_upgrade(req)) {
        c->stream.expires_never();
        auto ws = std::make_shared<WsSession>(c->stream.release_socket(), o.client_buffer_bytes);
        if (foxglove) open_foxglove(ws, std::move(req));
        else if (req.target() == "/live") open_dashboard(ws, std::move(req));
        return;  // other WebSocket paths: dropped
      }
      respond(c, req, foxglove);
    });
  }

  void respond(const std::shared_ptr<HttpConn>& c, const http::request<http::string_body>& req, bool foxglove) {
    auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req.version());
    res->set(http::field::server, "dcalnet");
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(false);
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find('?'));
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      res->result(http::status::method_not_allowed);
      res->set(http::field::allow, "GET, HEAD");
      res->body() = "read-only: only GET and HEAD\n";
    } else if (foxglove) {
      res->result(http::status::upgrade_required);
      res->body() = std::string("Foxglove WebSocket endpoint (") + foxglove::kSubprotocol + "): connect with Foxglove or Lichtblick\n";
    } else if (path == "/api/state") {
      res->set(http::field::content_type, "application/json");
      json j = state_json();
      j["series"] = view.series_json();
      res->body() = j.dump();
    } else if (path == "/api/window") {
      res->set(http::field::content_type, "application/json");
      res->body() = window_json(target).dump();
    } else if (const Asset* a = find_asset(path == "/" ? "/index.html" : path)) {
      res->set(http::field::content_type, a->type);
      res->body().assign(reinterpret_cast<const char*>(a->data), a->size);
    } else {
      res->result(http::status::not_found);
      res->body() = "not found\n";
    }
    res->prepare_payload();
    http::async_write(c->stream, *res, [c, res](beast::error_code, std::size_t) {
      beast::error_code ignored;
      c->stream.socket().shutdown(tcp::socket::shutdown_send, ignored);
    });
  }

  static double query_num(const std::string& target, const std::string& key, double fallback) {
    const auto q = target.find('?');
    if (q == std::string::npos) return fallback;
    const std::string qs = target.substr(q + 1);
    std::size_t p = 0;
    while (p < qs.size()) {
      const auto amp = qs.find('&', p);
      const std::string kv = qs.substr(p, amp == std::string::npos ? std::string::npos : amp - p);
      if (kv.rfind(key + "=", 0) == 0) {
        try {
          return std::stod(kv.substr(key.size() + 1));
        } catch (const std::exception&) {
          return fallback;
        }
      }
      if (amp == std::string::npos) break;
      p = amp + 1;
    }
    return fallback;
  }

  /// {"t_from","t_to","series":[{id,name,..., "w": width, "b": [[t_min,v_min,t_max,v_max],...]}]}
  json window_json(const std::string& target) {
    view.store().close_open();
    const double to = query_num(target, "to", view.store().latest_t());
    const double from = query_num(target, "from", to - 10.0);
    const auto max = static_cast<std::size_t>(std::clamp(query_num(target, "max", 2000), 10.0, 20000.0));
    json out = {{"t_from", from}, {"t_to", to}, {"series", json::array()}};
    const json defs = view.series_json();
    for (std::size_t i = 0; i < view.store().size(); ++i) {
      json s = defs[i];
      json b = json::array();
      for (const auto& k : view.store().window(i, from, to, max)) b.push_back(bucket_json(k));
      s["b"] = b;
      out["series"].push_back(s);
    }
    return out;
  }

  static json bucket_json(const live::Bucket& b) {
    if (b.n_finite == 0) return json::array({b.t0, nullptr, b.t0, nullptr});
    // in time order, so that a line through them is the signal's shape
    if (b.t_min <= b.t_max) return json::array({b.t_min, b.v_min, b.t_max, b.v_max});
    return json::array({b.t_max, b.v_max, b.t_min, b.v_min});
  }

  json state_json() {
    json s = view.state();
    std::lock_guard lk(m);
    s["info"] = info;
    s["server"] = {{"dropped_messages", st.dropped_messages}, {"foxglove_clients", st.foxglove_clients},
                   {"dashboard_clients", st.dashboard_clients}};
    return s;
  }

  // ---- Foxglove ----
  void open_foxglove(const std::shared_ptr<WsSession>& ws, http::request<http::string_body> req) {
    // The client must offer the subprotocol (spec: the server selects it or refuses).
    const std::string offered(req[http::field::sec_websocket_protocol]);
    if (offered.find(foxglove::kSubprotocol) == std::string::npos) return;
    fox.push_back(ws);
    ws->start(
        std::move(req), foxglove::kSubprotocol,
        [this](WsSession& s) {
          s.send(foxglove::server_info(o.name, std::to_string(::getpid())), false, true);
          if (!adv.empty()) s.send(foxglove::advertise(adv), false, true);
        },
        [this](WsSession& s, const std::string& text) {
          const auto op = foxglove::parse_client(text);
          if (op.subscribe) {
            for (const auto& [id, ch] : op.subscribe->subs) {
              if (!adv.count(ch)) {
                s.send(foxglove::status(foxglove::StatusLevel::Error, "unknown channel " + std::to_string(ch)), false, true);
                continue;
              }
              s.subs[id] = ch;
              // a late subscriber first gets what a transient-local DDS reader would
              if (const auto l = latched.find(ch); l != latched.end())
                for (const Pending& p : l->second) s.send_message_data(id, p.t_ns, p.json);
            }
          } else if (op.unsubscribe) {
            for (auto id : op.unsubscribe->ids) s.subs.erase(id);
          } else {
            s.send(foxglove::status(foxglove::StatusLevel::Error, op.error), false, true);
          }
        });
  }

  // ---- dashboard ----
  void open_dashboard(const std::shared_ptr<WsSession>& ws, http::request<http::string_body> req) {
    dash.push_back(ws);
    ws->start(
        std::move(req), nullptr,
        [this](WsSession& s) {
          // hello: the series, the state and the last 60 s (at most 3000 buckets a series)
          view.store().close_open();
          const double to = view.store().latest_t();
          json w = window_json("?from=" + std::to_string(to - 60.0) + "&to=" + std::to_string(to) + "&max=3000");
          json hello = {{"type", "hello"}, {"state", state_json()}, {"window", w},
                        {"fine_width", o.store.fine_width}};
          s.send(hello.dump(), false, true);
        },
        [](WsSession&, const std::string&) {});  // the page sends nothing that matters (read-only)
  }

  // ---- periodic work: one timer, every tick_s: drain the inbox, then push to the pages ----

  /// Returns the number of samples drained.
  std::vector<Pending> batch;  ///< server thread: the inbox being drained (its capacity kept)

  std::size_t drain_once() {
    batch.clear();
    std::vector<std::uint32_t> new_channels;
    {
      std::lock_guard lk(m);
      batch.swap(inbox);
      new_channels.swap(to_advertise);
      for (auto id : new_channels) adv[id] = channels.at(id);
    }
    prune(fox);
    if (!new_channels.empty()) {
      std::map<std::uint32_t, live::ChannelInfo> fresh;
      for (auto id : new_channels) fresh[id] = adv.at(id);
      const std::string msg = foxglove::advertise(fresh);
      for (auto& s : fox) s->send(msg, false, true);
    }
    const double now = wall_now();
    for (Pending& p : batch) {
      const auto it = adv.find(p.channel);
      if (it == adv.end()) continue;
      if (p.live) {
        p.live->feed(view, now);
      } else {
        const json j = json::parse(p.json, nullptr, false);
        if (!j.is_discarded()) view.on_sample(it->second.topic, j, now);
      }
      if (p.live && p.json.empty()) {  // its JSON text only if someone will read it
        bool wanted = it->second.latched > 0;
        for (const auto& f : fox)
          for (const auto& [sub, ch] : f->subs) wanted = wanted || ch == p.channel;
        if (!wanted) continue;
        p.live->write_json(p.json);
      }
      if (it->second.latched > 0) {
        auto& l = latched[p.channel];
        l.push_back(p);
        if (l.size() > it->second.latched) l.pop_front();
      }
      for (auto& s : fox)
        for (const auto& [sub, ch] : s->subs)
          if (ch == p.channel) s->send_message_data(sub, p.t_ns, p.json);
    }
    // a slow client hears about its losses, at most once a second
    for (auto& s : fox)
      if (s->dropped() > s->reported_dropped && now - s->last_report >= 1.0) {
        const std::uint64_t n = s->dropped() - s->reported_dropped;
        s->send(foxglove::status(
                    foxglove::StatusLevel::Warning,
                    std::to_string(n) + " messages dropped: this client reads slower than the data arrives (send buffer limit " +
                        std::to_string(o.client_buffer_bytes) + " bytes; " + std::to_string(s->dropped()) + " dropped in all)",
                    "dcalnet.dropped"),
                false, true);
        s->reported_dropped = s->dropped();
        s->last_report = now;
      }
    const std::size_t n = batch.size();
    batch.clear();  // (the samples' memory now, not at the next tick)
    std::lock_guard lk(m);
    st.samples += n;
    return n;
  }

  void prune(std::vector<std::shared_ptr<WsSession>>& v) {
    for (auto it = v.begin(); it != v.end();) {
      // closed, and no asio handler holds it any more
      if (!(*it)->open() && (*it).use_count() == 1) {
        dropped_closed += (*it)->dropped();
        dropped_bytes_closed += (*it)->dropped_bytes();
        fox_sent_closed += (*it)->sent;
        it = v.erase(it);
      } else {
        ++it;
      }
    }
  }

  void tick() {
    tick_timer.expires_after(std::chrono::microseconds(static_cast<std::int64_t>(o.tick_s * 1e6)));
    tick_timer.async_wait([this, self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      const std::size_t drained = drain_once();
      tick_once(drained == 0);
      tick();
    });
  }

  void tick_once(bool quiet) {
    prune(dash);
    // A source that went quiet (nothing in this tick: end of run) still shows its last samples.
    if (quiet) view.store().close_open();
    auto fresh = view.store().take_new();
    json upd = {{"type", "update"}, {"t", view.store().latest_t()}, {"stamp_ns", view.last_stamp_ns()}};
    if (view.store().size() != sent_series) {
      upd["series"] = view.series_json();
      sent_series = view.store().size();
    }
    json data = json::object();
    for (auto& [i, buckets] : fresh) {
      json b = json::array();
      for (const auto& k : buckets) b.push_back(bucket_json(k));
      data[std::to_string(i)] = std::move(b);
    }
    upd["data"] = std::move(data);
    // The state (latency percentiles, last values, services, alarms) every state_s; the buckets
    // and the newest stamp every tick.
    const double now = wall_now();
    const bool with_state = last_state_push < 0 || now - last_state_push >= o.state_s - 1e-3;
    json state;
    if (with_state) {
      state = state_json();
      last_state_push = now;
    }
    {
      std::lock_guard lk(m);
      if (with_state) state_cache = state;
      std::uint64_t dropped = dropped_closed, bytes = dropped_bytes_closed, sent = fox_sent_closed;
      for (auto& s : fox) dropped += s->dropped(), bytes += s->dropped_bytes(), sent += s->sent;
      for (auto& s : dash) dropped += s->dropped(), bytes += s->dropped_bytes();
      st.dropped_messages = dropped;
      st.dropped_bytes = bytes;
      st.foxglove_sent = sent;
      st.foxglove_subscriptions = 0;
      for (auto& s : fox) st.foxglove_subscriptions += s->open() ? s->subs.size() : 0;
      st.foxglove_clients = static_cast<std::uint64_t>(std::count_if(fox.begin(), fox.end(), [](auto& s) { return s->open(); }));
      st.dashboard_clients = static_cast<std::uint64_t>(std::count_if(dash.begin(), dash.end(), [](auto& s) { return s->open(); }));
      st.store_bytes = view.store().memory_bytes();
    }
    if (with_state) upd["state"] = std::move(state);
    if (dash.empty()) return;
    const std::string msg = upd.dump();
    // A page that cannot keep up misses this update (counted in the state's dropped_messages).
    for (auto& s : dash) s->send(msg, false);
  }

  void shutdown() {
    if (stopped.exchange(true)) return;
    net::post(ioc, [self = shared_from_this()] {
      beast::error_code ec;
      self->http_acc.close(ec);
      self->fox_acc.close(ec);
      self->tick_timer.cancel();
      for (auto& s : self->fox) s->close();
      for (auto& s : self->dash) s->close();
    });
    // let the close frames go out, then stop
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ioc.stop();
    if (thread.joinable()) thread.join();
  }
};

WebServer::WebServer(ServerOptions o) : impl_(std::make_shared<Impl>(std::move(o))) { impl_->start(); }
WebServer::~WebServer() { stop(); }
void WebServer::stop() { impl_->shutdown(); }

unsigned short WebServer::http_port() const { return impl_->http_acc.local_endpoint().port(); }
unsigned short WebServer::foxglove_port() const { return impl_->o.foxglove ? impl_->fox_acc.local_endpoint().port() : 0; }
std::string WebServer::dashboard_url() const { return "http://" + impl_->o.http.host + ":" + std::to_string(http_port()) + "/"; }
std::string WebServer::foxglove_url() const {
  return impl_->o.foxglove ? "ws://" + impl_->o.foxglove->host + ":" + std::to_string(foxglove_port()) : "";
}

std::uint32_t WebServer::add_channel(const live::ChannelInfo& c) {
  std::lock_guard lk(impl_->m);
  for (const auto& [id, ch] : impl_->channels)
    if (ch.topic == c.topic) return id;
  const auto id = static_cast<std::uint32_t>(impl_->channels.size() + 1);
  impl_->channels[id] = c;
  impl_->to_advertise.push_back(id);
  return id;
}

void WebServer::publish(std::uint32_t channel, std::uint64_t t_ns, std::string j) {
  std::lock_guard lk(impl_->m);
  // Drained every tick (~33 ms); 2^18 samples is minutes of every topic: only a stalled server gets here.
  if (impl_->inbox.size() >= (1u << 18)) {
    ++impl_->st.dropped_messages;
    return;
  }
  impl_->inbox.push_back({channel, t_ns, std::move(j), nullptr});
}

void WebServer::publish(std::uint32_t channel, std::uint64_t t_ns, std::shared_ptr<const LiveSample> sample) {
  std::lock_guard lk(impl_->m);
  if (impl_->inbox.size() >= (1u << 18)) {
    ++impl_->st.dropped_messages;
    return;
  }
  impl_->inbox.push_back({channel, t_ns, {}, std::move(sample)});
}

void WebServer::with_view(std::function<void(live::RunView&)> f) {
  net::post(impl_->ioc, [impl = impl_, f = std::move(f)] { f(impl->view); });
}

void WebServer::set_info(const json& info) {
  std::lock_guard lk(impl_->m);
  impl_->info = info;
}

json WebServer::state() const {
  std::lock_guard lk(impl_->m);
  return impl_->state_cache;
}

ServerStats WebServer::stats() const {
  std::lock_guard lk(impl_->m);
  return impl_->st;
}

}  // namespace dcalnet::web
