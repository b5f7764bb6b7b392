#include "server/connection_stream.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>

namespace sphdrop::server {

namespace {

using std::chrono::milliseconds;
constexpr std::size_t kChunk = 16 * 1024;
constexpr milliseconds kStopCheck{200};  // how soon a waiting connection sees stop()

void ip_and_port(const sockaddr_storage& addr, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = "";
  if (addr.ss_family == AF_INET) {
    const auto& a = reinterpret_cast<const sockaddr_in&>(addr);
    ::inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
    port = ntohs(a.sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto& a = reinterpret_cast<const sockaddr_in6&>(addr);
    ::inet_ntop(AF_INET6, &a.sin6_addr, text, sizeof text);
    port = ntohs(a.sin6_port);
  }
  ip = text;
}

}  // namespace

ConnectionStream::ConnectionStream(socket_t sock, const ConnectionLimits& limits)
    : sock_(sock), limits_(limits), request_deadline_(Clock::now() + limits.request) {}

bool ConnectionStream::wait(short events, milliseconds limit, Clock::time_point deadline) const {
  const auto now = Clock::now();
  if (now >= deadline) return false;
  const auto left = std::chrono::duration_cast<milliseconds>(deadline - now) + milliseconds(1);
  pollfd p{sock_, events, 0};
  int r;
  do {
    r = ::poll(&p, 1, static_cast<int>(std::min(limit, left).count()));
  } while (r < 0 && errno == EINTR);
  if (r <= 0) return false;
  // readable includes a peer's close (POLLHUP/POLLERR): recv() then reports it
  return (p.revents & events) != 0 || (events == POLLIN && (p.revents & (POLLHUP | POLLERR)));
}

ssize_t ConnectionStream::receive(std::size_t at_most) {
  const std::size_t old = buffer_.size();
  buffer_.resize(old + at_most);
  ssize_t n;
  do {
    n = ::recv(sock_, &buffer_[old], at_most, 0);
  } while (n < 0 && errno == EINTR);
  buffer_.resize(old + static_cast<std::size_t>(std::max<ssize_t>(n, 0)));
  return n;
}

std::optional<ConnectionStream::Head> ConnectionStream::scan_head() {
  for (;;) {
    const std::size_t nl = buffer_.find('\n', scan_);
    if (nl == std::string::npos) {
      if (buffer_.size() - head_begin_ > limits_.max_head_bytes) return Head::TooLarge;
      return std::nullopt;
    }
    const bool blank = nl == scan_ + 1 && buffer_[scan_] == '\r';
    scan_ = nl + 1;
    if (scan_ - head_begin_ > limits_.max_head_bytes) return Head::TooLarge;
    if (!request_line_seen_) {
      request_line_seen_ = true;
    } else if (blank) {
      head_end_ = scan_;
      return Head::Ready;
    } else if (++fields_ > limits_.max_header_fields) {
      return Head::TooManyFields;
    }
  }
}

ConnectionStream::Head ConnectionStream::read_head(const std::function<bool()>& serving) {
  buffer_.erase(0, read_pos_);  // what httplib read of the previous request
  read_pos_ = head_begin_ = head_end_ = scan_ = fields_ = 0;
  request_line_seen_ = false;
  deadline_passed_ = false;

  const auto idle_end = Clock::now() + limits_.idle;
  while (buffer_.empty()) {
    if (!serving() || Clock::now() >= idle_end) return Head::Idle;
    if (!wait(POLLIN, kStopCheck, idle_end)) continue;
    if (receive(kChunk) <= 0) return Head::Closed;
  }
  const auto start = Clock::now();
  const auto head_deadline = start + limits_.head;
  request_deadline_ = start + limits_.request;
  for (;;) {
    if (const auto h = scan_head()) return *h;
    if (!serving()) return Head::Idle;
    if (Clock::now() >= head_deadline) return Head::Timeout;
    if (!wait(POLLIN, kStopCheck, head_deadline)) continue;
    if (receive(kChunk) <= 0) return Head::Closed;
  }
}

void ConnectionStream::edit_head(const std::function<void(std::string& head)>& edit) {
  std::string head = buffer_.substr(head_begin_, head_end_ - head_begin_);
  edit(head);
  buffer_.replace(head_begin_, head_end_ - head_begin_, head);
  head_end_ = head_begin_ + head.size();
}

void ConnectionStream::send_and_drain(const std::string& response, milliseconds drain) {
  for (std::size_t sent = 0; sent < response.size();) {
    const ssize_t n = write(response.data() + sent, response.size() - sent);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  ::shutdown(sock_, SHUT_WR);
  buffer_.clear();
  read_pos_ = 0;
  char sink[kChunk];
  const auto end = Clock::now() + 5 * drain;  // bounded in all; each gap at most `drain`
  while (wait(POLLIN, drain, end)) {
    ssize_t n;
    do {
      n = ::recv(sock_, sink, sizeof sink, 0);
    } while (n < 0 && errno == EINTR);
    if (n <= 0) break;
  }
}

bool ConnectionStream::is_readable() const {
  return read_pos_ < buffer_.size() || wait(POLLIN, limits_.io, request_deadline_);
}

bool ConnectionStream::is_writable() const {
  return wait(POLLOUT, limits_.io, Clock::time_point::max());
}

ssize_t ConnectionStream::read(char* ptr, size_t size) {
  if (read_pos_ < buffer_.size()) {
    const std::size_t n = std::min(size, buffer_.size() - read_pos_);
    std::copy_n(buffer_.data() + read_pos_, n, ptr);
    read_pos_ += n;
    return static_cast<ssize_t>(n);
  }
  if (!wait(POLLIN, limits_.io, request_deadline_)) {
    if (Clock::now() >= request_deadline_) deadline_passed_ = true;
    return -1;
  }
  ssize_t n;
  do {
    n = ::recv(sock_, ptr, size, 0);
  } while (n < 0 && errno == EINTR);
  return n;
}

ssize_t ConnectionStream::write(const char* ptr, size_t size) {
  if (!is_writable()) return -1;
  ssize_t n;
  do {
    n = ::send(sock_, ptr, size, MSG_NOSIGNAL);
  } while (n < 0 && errno == EINTR);
  return n;
}

void ConnectionStream::get_remote_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getpeername(sock_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) ip_and_port(addr, ip, port);
}

void ConnectionStream::get_local_ip_and_port(std::string& ip, int& port) const {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(sock_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) ip_and_port(addr, ip, port);
}

}  // namespace sphdrop::server
