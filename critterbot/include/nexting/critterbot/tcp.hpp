#pragma once
// The few TCP calls a Disco link needs, over POSIX sockets, each with a deadline: a connection that is
// never answered, or a peer that stops reading, is a timeout that the caller handles, never a hang.
// Errors are nexting::link_error (a std::runtime_error) naming the call and the address; writes never
// raise SIGPIPE (MSG_NOSIGNAL).

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace nexting::critterbot::tcp {

/// A connection or listening failure: the peer went away, refused, or did not answer in time.
struct link_error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using clock = std::chrono::steady_clock;

/// An owned file descriptor, closed when it goes.
class socket_handle {
 public:
  socket_handle() = default;
  explicit socket_handle(int fd) : fd_(fd) {}
  socket_handle(socket_handle&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  socket_handle& operator=(socket_handle&& o) noexcept {
    if (this != &o) {
      close();
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  socket_handle(const socket_handle&) = delete;
  socket_handle& operator=(const socket_handle&) = delete;
  ~socket_handle() { close(); }
  int fd() const { return fd_; }
  bool open() const { return fd_ >= 0; }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

namespace detail {
inline std::string describe(const std::string& host, int port) { return host + ":" + std::to_string(port); }
[[noreturn]] inline void fail(const std::string& what, const std::string& where, int error) {
  throw link_error(what + " " + where + ": " + std::strerror(error));
}
inline sockaddr_in address(const std::string& host, int port) {
  if (port < 1 || port > 65535) throw std::invalid_argument("tcp: port " + std::to_string(port) + " is not in [1, 65535]");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1)
    throw std::invalid_argument("tcp: '" + host + "' is not an IPv4 address (e.g. 127.0.0.1)");
  return a;
}
inline void set_nonblocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK); }
inline int milliseconds_until(clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - clock::now()).count();
  return left <= 0 ? 0 : static_cast<int>(std::min<long long>(left, 1 << 30));
}
/// Waits until fd is ready for `events` or the deadline passes; false on timeout.
inline bool wait(int fd, short events, clock::time_point deadline) {
  for (;;) {
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, milliseconds_until(deadline));
    if (r > 0) return true;
    if (r == 0) return false;
    if (errno != EINTR) return false;
  }
}
}  // namespace detail

/// A listening socket on host:port (port 0: any free port; see bound_port), non-blocking.
inline socket_handle listen_on(const std::string& host, int port) {
  const sockaddr_in a = detail::address(host, port == 0 ? 1 : port);
  sockaddr_in bind_to = a;
  if (port == 0) bind_to.sin_port = 0;
  socket_handle s(::socket(AF_INET, SOCK_STREAM, 0));
  if (!s.open()) detail::fail("tcp: socket for", detail::describe(host, port), errno);
  const int yes = 1;
  ::setsockopt(s.fd(), SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  if (::bind(s.fd(), reinterpret_cast<const sockaddr*>(&bind_to), sizeof bind_to) != 0)
    detail::fail("tcp: cannot listen on", detail::describe(host, port), errno);
  if (::listen(s.fd(), 8) != 0) detail::fail("tcp: cannot listen on", detail::describe(host, port), errno);
  detail::set_nonblocking(s.fd());
  return s;
}

/// The port a listening socket is bound to.
inline int bound_port(const socket_handle& s) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(s.fd(), reinterpret_cast<sockaddr*>(&a), &n);
  return ntohs(a.sin_port);
}

/// A client waiting on a listening socket, if one is there now (non-blocking).
inline socket_handle accept_now(const socket_handle& listener) {
  socket_handle c(::accept(listener.fd(), nullptr, nullptr));
  if (c.open()) {
    detail::set_nonblocking(c.fd());
    const int yes = 1;
    ::setsockopt(c.fd(), IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  }
  return c;
}

/// Connects to host:port within `timeout`; throws link_error if refused or not answered in time.
inline socket_handle connect_to(const std::string& host, int port, clock::duration timeout) {
  const sockaddr_in a = detail::address(host, port);
  socket_handle s(::socket(AF_INET, SOCK_STREAM, 0));
  if (!s.open()) detail::fail("tcp: socket for", detail::describe(host, port), errno);
  detail::set_nonblocking(s.fd());
  if (::connect(s.fd(), reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    if (errno != EINPROGRESS) detail::fail("tcp: cannot connect to", detail::describe(host, port), errno);
    if (!detail::wait(s.fd(), POLLOUT, clock::now() + timeout))
      throw link_error("tcp: no answer from " + detail::describe(host, port) + " within the connect timeout");
    int error = 0;
    socklen_t n = sizeof error;
    ::getsockopt(s.fd(), SOL_SOCKET, SO_ERROR, &error, &n);
    if (error != 0) detail::fail("tcp: cannot connect to", detail::describe(host, port), error);
  }
  const int yes = 1;
  ::setsockopt(s.fd(), IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  return s;
}

/// Sends all of bytes before the deadline; throws link_error if the peer is gone or stops reading.
inline void send_all(const socket_handle& s, const std::string& bytes, clock::time_point deadline) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(s.fd(), bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (!detail::wait(s.fd(), POLLOUT, deadline)) throw link_error("tcp: the peer stopped reading (send timed out)");
      continue;
    }
    detail::fail("tcp: send", "failed", errno);
  }
}

/// The bytes sent on s that the peer has not acknowledged yet (Linux's SIOCOUTQ), or 0 where that cannot
/// be asked. A peer that takes nothing while this is above 0 has a full receive buffer: it stopped reading.
inline std::size_t unacknowledged_bytes(const socket_handle& s) {
  int queued = 0;
#ifdef TIOCOUTQ
  if (::ioctl(s.fd(), TIOCOUTQ, &queued) != 0) queued = 0;
#endif
  return static_cast<std::size_t>(std::max(queued, 0));
}

/// Whatever bytes arrive before the deadline (at most `capacity`), appended to `out`: the count, 0 on
/// timeout. Throws link_error when the peer has closed the connection or it failed.
inline std::size_t receive_some(const socket_handle& s, std::string& out, std::size_t capacity, clock::time_point deadline) {
  if (!detail::wait(s.fd(), POLLIN, deadline)) return 0;
  const std::size_t before = out.size();
  out.resize(before + capacity);
  for (;;) {
    const ssize_t n = ::recv(s.fd(), out.data() + before, capacity, 0);
    if (n < 0 && errno == EINTR) continue;
    const int error = errno;
    out.resize(before + (n > 0 ? static_cast<std::size_t>(n) : 0));
    if (n > 0) return static_cast<std::size_t>(n);
    if (n == 0) throw link_error("tcp: the peer closed the connection");
    if (error == EAGAIN || error == EWOULDBLOCK) return 0;
    detail::fail("tcp: receive", "failed", error);
  }
}

}  // namespace nexting::critterbot::tcp
