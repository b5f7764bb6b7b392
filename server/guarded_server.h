// httplib::Server with connection handling that hostile clients cannot exhaust (issue 9: #2 slow
// and idle sockets, #3 unbounded headers, #9 keep-alive latency). cpp-httplib 0.11.4 serves a
// connection on one of a fixed pool of threads for its whole keep-alive life, reads headers
// without a deadline or a count limit, and leaves Nagle on; here:
// - every connection gets its own thread, up to `max_connections` (threads are made on demand
//   and retire after a minute idle); beyond the cap a connection is answered 503 and closed
//   on the accepting thread without reading more than is already there;
// - the keep-alive loop is ours (the library's private virtual process_and_close_socket is
//   overridden, as a derived class may): each request head is buffered by a ConnectionStream
//   under the head deadline and the byte and field caps (refusals: 408, 431), then parsed and
//   routed by the library's protected process_request() from that buffer;
// - idle connections close after ConnectionLimits::idle; TCP_NODELAY on every accepted socket.
#pragma once

#include "server/connection_stream.h"

#include <httplib.h>

#include <atomic>
#include <cstddef>
#include <string>

namespace sphdrop::server {

struct ConnectionOptions {
  ConnectionLimits limits;
  std::size_t max_connections = 512;
  std::size_t max_requests_per_connection = 1000;
};

/// Counts for /metrics; all monotonic except `open`.
struct ConnectionCounters {
  std::atomic<long> open{0};
  std::atomic<long> accepted{0};
  std::atomic<long> refused_busy{0};      // 503 at the connection cap
  std::atomic<long> head_timeouts{0};     // 408: head not complete within the deadline
  std::atomic<long> head_too_large{0};    // 431: too many bytes or header fields
  std::atomic<long> body_timeouts{0};     // 408: body not complete within the request deadline
  std::atomic<long> idle_closed{0};       // closed by the server after the idle timeout
};

class GuardedServer : public httplib::Server {
 public:
  explicit GuardedServer(ConnectionOptions options);

  /// 0.11.4 listens with a compiled-in backlog of 5 (CPPHTTPLIB_LISTEN_BACKLOG): a burst of
  /// pollers overflows it and the kernel drops SYNs, which clients retry only after 1 s. Linux
  /// lets listen() be called again on a listening socket to enlarge the backlog.
  void widen_backlog(int backlog);

  const ConnectionOptions& options() const { return options_; }
  const ConnectionCounters& counters() const { return counters_; }

  /// The connection of the request being handled on this thread (nullptr elsewhere).
  static ConnectionStream* current_stream();
  /// Ends the current connection once the response is written (an unread body is still on the
  /// wire, or the request missed its deadline).
  static void close_after_response();

 private:
  bool process_and_close_socket(socket_t sock) override;
  void serve_connection(socket_t sock);
  /// Answers a head that was refused before parsing, and logs it.
  void refuse_head(ConnectionStream& stream, ConnectionStream::Head why);
  void refuse_busy(socket_t sock);

  ConnectionOptions options_;
  ConnectionCounters counters_;
};

/// RFC 9110 14.1.2: a last-byte-pos beyond the representation means "to the end". cpp-httplib
/// 0.11.4 answers 416 when a Range number does not fit 64 bits; this rewrites every number of
/// more than 18 digits in a Range header of a request head to 18 nines, which means the same
/// for any real file (a first-byte-pos stays unsatisfiable, a last-byte-pos is clamped).
void clamp_range_numbers(std::string& head);

/// A complete HTTP/1.1 response with a problem+json body and Connection: close, for answers
/// written before the library parsed anything (408, 431, 503).
std::string raw_problem_response(int status, const char* reason, const char* type,
                                 const std::string& detail);

}  // namespace sphdrop::server
