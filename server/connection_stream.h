// One client connection as an httplib::Stream that a hostile client cannot hold open or fill:
// the whole request head (request line and headers) is read into a bounded buffer before
// cpp-httplib parses it, under a deadline, a byte cap and a header-field cap; the body is read
// under the request's deadline; every wait is a poll() with a timeout. cpp-httplib 0.11.4 has
// only a per-read timeout, no deadline and no cap on the number of header lines (issue 9, #2/#3).
#pragma once

#include <httplib.h>

#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace sphdrop::server {

struct ConnectionLimits {
  std::chrono::milliseconds idle{5000};      // no request started: the connection is closed
  std::chrono::milliseconds head{10000};     // first byte of a request to the end of its head
  std::chrono::milliseconds request{60000};  // first byte of a request to the end of its body
  std::chrono::milliseconds io{5000};        // one wait for the socket to become readable/writable
  std::size_t max_head_bytes = 64 * 1024;    // request line + header fields
  std::size_t max_header_fields = 100;
};

class ConnectionStream : public httplib::Stream {
 public:
  using Clock = std::chrono::steady_clock;

  ConnectionStream(socket_t sock, const ConnectionLimits& limits);

  enum class Head {
    Ready,          // a whole head is buffered: hand the stream to process_request
    Closed,         // the peer closed (or reset) before a request started
    Idle,           // no request started within the idle timeout (or the server stops)
    Timeout,        // a head started but did not end within the head deadline: 408
    TooLarge,       // the head exceeds max_head_bytes: 431
    TooManyFields,  // more than max_header_fields header lines: 431
  };
  /// Waits for the next request and buffers its head. `serving()` turns false when the server
  /// stops; a wait then ends within 200 ms.
  Head read_head(const std::function<bool()>& serving);

  /// Sends a complete response written by the caller (a refusal before parsing), then drains
  /// what the client still sends, discarding it, until it pauses for `drain` (5 x `drain` at
  /// most), so that the client reads the response before the connection closes.
  void send_and_drain(const std::string& response, std::chrono::milliseconds drain);

  /// Lets `edit` rewrite the buffered head (Ready) before cpp-httplib parses it.
  void edit_head(const std::function<void(std::string& head)>& edit);

  /// True once a read failed because the request's deadline passed (the handler answers 408).
  bool deadline_passed() const { return deadline_passed_; }

  bool is_readable() const override;
  bool is_writable() const override;
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override;
  void get_local_ip_and_port(std::string& ip, int& port) const override;
  socket_t socket() const override { return sock_; }

 private:
  /// Waits up to `limit` (and never past `deadline`) for `events`; true when ready.
  bool wait(short events, std::chrono::milliseconds limit, Clock::time_point deadline) const;
  /// Receives into the buffer; the count, 0 at end of stream, -1 on error.
  ssize_t receive(std::size_t at_most);
  /// Looks for the end of the head from scan_ (sets head_end_): Ready, a refusal, or nothing
  /// while more bytes are needed.
  std::optional<Head> scan_head();

  socket_t sock_;
  ConnectionLimits limits_;
  std::string buffer_;         // bytes received and not yet read by httplib
  std::size_t read_pos_ = 0;   // next byte httplib reads
  std::size_t head_begin_ = 0, head_end_ = 0, scan_ = 0, fields_ = 0;
  bool request_line_seen_ = false;
  Clock::time_point request_deadline_;
  bool deadline_passed_ = false;
};

}  // namespace sphdrop::server
