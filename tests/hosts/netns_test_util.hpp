#pragma once
// Helpers for tests that make namespace hosts: UDP sockets opened inside a host (setns in a
// short-lived thread: the socket stays in that namespace), and waiting for a condition.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "hosts/netns.hpp"

namespace dcalnet::hosts::test {

/// A UDP socket bound inside namespace `ns` to `port` (0 = any).
class NsUdp {
 public:
  NsUdp(const std::string& ns, std::uint16_t port) {
    std::string err;
    std::thread t([&] {
      try {
        enter_namespace(ns);
      } catch (const std::exception& e) {
        err = e.what();
        return;
      }
      fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
      sockaddr_in a{};
      a.sin_family = AF_INET;
      a.sin_port = htons(port);
      a.sin_addr.s_addr = htonl(INADDR_ANY);
      if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
        err = std::string("socket/bind: ") + std::strerror(errno);
    });
    t.join();
    if (!err.empty()) throw std::runtime_error(ns + ": " + err);
    // Root may exceed rmem_max: room for every frame a test sends in one batch.
    int big = 8 << 20;
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUFFORCE, &big, sizeof big);
  }
  ~NsUdp() {
    if (fd_ >= 0) ::close(fd_);
  }
  NsUdp(const NsUdp&) = delete;
  NsUdp& operator=(const NsUdp&) = delete;

  bool send(const std::string& addr, std::uint16_t port, const std::string& payload) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    ::inet_pton(AF_INET, addr.c_str(), &a.sin_addr);
    return ::sendto(fd_, payload.data(), payload.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a) ==
           static_cast<ssize_t>(payload.size());
  }
  /// Receives one datagram within `quiet` into *payload; false if none came.
  bool drain_one(std::chrono::milliseconds quiet, std::string* payload) {
    char buf[2048];
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(quiet.count())) <= 0) return false;
    const ssize_t got = ::recv(fd_, buf, sizeof buf, 0);
    if (got < 0) return false;
    payload->assign(buf, static_cast<std::size_t>(got));
    return true;
  }
  /// Receives every datagram that arrives until `quiet` passes without one; returns the count.
  int drain(std::chrono::milliseconds quiet, std::string* last = nullptr) {
    int n = 0;
    char buf[2048];
    for (;;) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(quiet.count())) <= 0) return n;
      const ssize_t got = ::recv(fd_, buf, sizeof buf, 0);
      if (got > 0) {
        ++n;
        if (last) last->assign(buf, static_cast<std::size_t>(got));
      }
    }
  }

 private:
  int fd_ = -1;
};

/// Polls `cond` every 20 ms until it holds (true) or `timeout` passes (false).
inline bool eventually(const std::function<bool()>& cond, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return cond();
}

/// true if a namespace of that name exists.
inline bool ns_exists(const std::string& ns) {
  for (const auto& n : list_namespaces())
    if (n == ns) return true;
  return false;
}

}  // namespace dcalnet::hosts::test
