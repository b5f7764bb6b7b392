#include "server/guarded_server.h"

#include "jobs/log.h"
#include "server/http_util.h"

#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <condition_variable>
#include <deque>
#include <functional>
#include <list>
#include <mutex>
#include <system_error>
#include <thread>

namespace sphdrop::server {

namespace {

using namespace std::chrono_literals;

thread_local bool t_over_capacity = false;  // set while the queue runs a task it refuses
thread_local ConnectionStream* t_stream = nullptr;
thread_local bool t_close_after = false;

/// A TaskQueue with one thread per connection, up to a cap: threads are started on demand and
/// retire after `kRetireAfter` without work. At the cap, enqueue() runs the task at once on the
/// calling (accepting) thread with t_over_capacity set, and the task answers 503 and closes.
class ConnectionThreads : public httplib::TaskQueue {
 public:
  explicit ConnectionThreads(std::size_t cap) : cap_(cap) {}
  ~ConnectionThreads() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    std::unique_lock<std::mutex> lock(mutex_);
    join_retired();
    if (busy_ + tasks_.size() >= cap_) {
      lock.unlock();
      return refuse(fn);
    }
    if (idle_ > tasks_.size()) {  // a waiting thread for every pending task and this one
      tasks_.push_back(std::move(fn));
      cv_.notify_one();
      return;
    }
    threads_.emplace_back();
    const auto self = std::prev(threads_.end());
    try {
      *self = std::thread([this, self] { work(self); });
    } catch (const std::system_error&) {  // no thread to be had (limits): refuse this one
      threads_.erase(self);
      lock.unlock();
      refuse(fn);
      return;
    }
    tasks_.push_back(std::move(fn));
  }

  void shutdown() override {
    std::list<std::thread> all;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      all.splice(all.end(), threads_);
      all.splice(all.end(), retired_);
    }
    cv_.notify_all();
    for (auto& t : all)
      if (t.joinable()) t.join();
  }

 private:
  static constexpr auto kRetireAfter = 60s;

  static void refuse(const std::function<void()>& fn) {
    t_over_capacity = true;
    fn();
    t_over_capacity = false;
  }

  void work(std::list<std::thread>::iterator self) {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      ++idle_;
      const bool got = cv_.wait_for(lock, kRetireAfter, [&] { return stopping_ || !tasks_.empty(); });
      --idle_;
      if (!tasks_.empty()) {
        auto fn = std::move(tasks_.front());
        tasks_.pop_front();
        ++busy_;
        lock.unlock();
        fn();
        lock.lock();
        --busy_;
        continue;
      }
      if (stopping_) return;  // shutdown() owns and joins every thread now
      if (!got) {             // a minute without work: hand the handle over to be joined
        retired_.splice(retired_.end(), threads_, self);
        return;
      }
    }
  }

  void join_retired() {  // called under the lock; the retired threads are returning
    for (auto& t : retired_) t.join();
    retired_.clear();
  }

  const std::size_t cap_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> tasks_;
  std::list<std::thread> threads_, retired_;
  std::size_t busy_ = 0, idle_ = 0;
  bool stopping_ = false;
};

const char* reason_of(int status) {
  switch (status) {
    case 408: return "Request Timeout";
    case 431: return "Request Header Fields Too Large";
    case 503: return "Service Unavailable";
    default: return "Error";
  }
}

std::string peer_of(const ConnectionStream& s) {
  std::string ip;
  int port = 0;
  s.get_remote_ip_and_port(ip, port);
  return ip;
}

}  // namespace

void clamp_range_numbers(std::string& head) {
  static const std::string kNines = "999999999999999999";  // 18 digits: fits ssize_t
  for (std::size_t line = 0; line < head.size();) {
    std::size_t end = head.find('\n', line);
    if (end == std::string::npos) end = head.size();
    if (end - line > 6 && lower(head.substr(line, 6)) == "range:") {
      for (std::size_t i = line + 6; i < end;) {
        if (head[i] < '0' || head[i] > '9') {
          ++i;
          continue;
        }
        std::size_t j = i;
        while (j < end && head[j] >= '0' && head[j] <= '9') ++j;
        if (j - i > kNines.size()) {
          head.replace(i, j - i, kNines);
          end -= (j - i) - kNines.size();
          j = i + kNines.size();
        }
        i = j;
      }
    }
    line = end + 1;
  }
}

std::string raw_problem_response(int status, const char* reason, const char* type,
                                 const std::string& detail) {
  const json body = {{"type", our_type(type)}, {"title", reason}, {"status", status}, {"detail", detail}};
  const std::string text = to_text(body);
  std::string r = "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\n";
  r += "Content-Type: application/problem+json\r\n";
  r += "Content-Length: " + std::to_string(text.size()) + "\r\n";
  if (status == 503) r += "Retry-After: 1\r\n";
  r += "Connection: close\r\n\r\n" + text;
  return r;
}

GuardedServer::GuardedServer(ConnectionOptions options) : options_(options) {
  const std::size_t cap = std::max<std::size_t>(1, options_.max_connections);
  new_task_queue = [cap] { return new ConnectionThreads(cap); };
  const auto idle_s = std::chrono::duration_cast<std::chrono::seconds>(options_.limits.idle).count();
  set_keep_alive_timeout(static_cast<time_t>(std::max<long long>(1, idle_s)));  // what the Keep-Alive header says
  set_keep_alive_max_count(std::max<std::size_t>(1, options_.max_requests_per_connection));
  set_tcp_nodelay(true);
}

void GuardedServer::widen_backlog(int backlog) {
  const auto fd = svr_sock_.load();
  if (fd != INVALID_SOCKET) ::listen(fd, backlog);
}

ConnectionStream* GuardedServer::current_stream() { return t_stream; }
void GuardedServer::close_after_response() { t_close_after = true; }

bool GuardedServer::process_and_close_socket(socket_t sock) {
  ++counters_.accepted;
  if (t_over_capacity) {
    refuse_busy(sock);
  } else {
    ++counters_.open;
    try {
      serve_connection(sock);
    } catch (const std::exception& e) {  // outside any handler (e.g. no memory): this connection ends
      t_stream = nullptr;
      jobs::log_line("http", std::string("connection ended by an error: ") + loggable(e.what()));
    }
    --counters_.open;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return true;
}

void GuardedServer::serve_connection(socket_t sock) {
  const int on = 1;
  ::setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
  ConnectionStream stream(sock, options_.limits);
  const auto serving = [this] { return svr_sock_.load() != INVALID_SOCKET; };
  for (std::size_t served = 0; served < options_.max_requests_per_connection; ++served) {
    const auto head = stream.read_head(serving);
    if (head == ConnectionStream::Head::Idle) ++counters_.idle_closed;
    if (head == ConnectionStream::Head::Idle || head == ConnectionStream::Head::Closed) return;
    if (head != ConnectionStream::Head::Ready) return refuse_head(stream, head);
    stream.edit_head(clamp_range_numbers);
    const bool last = served + 1 == options_.max_requests_per_connection;
    bool client_closes = false;
    t_stream = &stream;
    t_close_after = false;
    const bool ok = process_request(stream, last, client_closes, nullptr);
    t_stream = nullptr;
    if (stream.deadline_passed()) ++counters_.body_timeouts;
    if (!ok || client_closes || t_close_after || stream.deadline_passed()) return;
  }
}

void GuardedServer::refuse_head(ConnectionStream& stream, ConnectionStream::Head why) {
  const auto& l = options_.limits;
  int status = 431;
  std::string detail;
  const char* type = "request-header-fields-too-large";
  switch (why) {
    case ConnectionStream::Head::Timeout:
      ++counters_.head_timeouts;
      status = 408;
      type = "request-timeout";
      detail = "the request line and headers did not arrive within " +
               std::to_string(l.head.count()) + " ms";
      break;
    case ConnectionStream::Head::TooLarge:
      ++counters_.head_too_large;
      detail = "the request line and headers exceed " + std::to_string(l.max_head_bytes) + " bytes";
      break;
    default:
      ++counters_.head_too_large;
      detail = "more than " + std::to_string(l.max_header_fields) + " header fields";
      break;
  }
  const std::string peer = peer_of(stream);  // before the peer may have reset the connection
  stream.send_and_drain(raw_problem_response(status, reason_of(status), type, detail), 1000ms);
  jobs::log_line("http", peer + " (request head) " + std::to_string(status) + " " + detail);
}

void GuardedServer::refuse_busy(socket_t sock) {
  ++counters_.refused_busy;
  const std::string r = raw_problem_response(
      503, reason_of(503), "too-many-connections",
      "the server serves " + std::to_string(options_.max_connections) +
          " connections at once; retry shortly");
  // on the accepting thread: never block (the send buffer of a fresh socket has room)
  ::send(sock, r.data(), r.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
  char sink[4096];
  while (::recv(sock, sink, sizeof sink, MSG_DONTWAIT) > 0) {
  }
}

}  // namespace sphdrop::server
