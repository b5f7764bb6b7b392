#include "server/callbacks.h"

#include "jobs/log.h"

#include <httplib.h>

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace sphdrop::server {

namespace {

constexpr std::size_t kMaxUrlLength = 2048;
const char* const kKinds[] = {"successUri", "inProgressUri", "failedUri"};

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr v4{};
  return inet_pton(AF_INET, host.c_str(), &v4) == 1 && (ntohl(v4.s_addr) >> 24) == 127;
}

/// Every address the name resolves to is a loopback address.
bool resolves_to_loopback_only(const std::string& host) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || !found) return false;
  bool all = true;
  for (const addrinfo* a = found; a; a = a->ai_next) {
    if (a->ai_family == AF_INET) {
      const auto* in = reinterpret_cast<const sockaddr_in*>(a->ai_addr);
      all = all && (ntohl(in->sin_addr.s_addr) >> 24) == 127;
    } else if (a->ai_family == AF_INET6) {
      const auto* in6 = reinterpret_cast<const sockaddr_in6*>(a->ai_addr);
      all = all && IN6_IS_ADDR_LOOPBACK(&in6->sin6_addr);
    } else {
      all = false;
    }
  }
  freeaddrinfo(found);
  return all;
}

bool valid_host_name(const std::string& host) {
  if (host.empty() || host.size() > 253) return false;
  return std::all_of(host.begin(), host.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '.' || c == '-' || c == ':';  // ':' only inside brackets (v6)
  });
}

}  // namespace

std::string CallbackUrl::origin() const {
  const bool v6 = host.find(':') != std::string::npos;
  return scheme + "://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::optional<CallbackUrl> parse_callback_url(const std::string& url, const CallbackPolicy& policy,
                                              std::string& problem) {
  if (url.empty() || url.size() > kMaxUrlLength) {
    problem = "must be a URL of 1 to " + std::to_string(kMaxUrlLength) + " characters";
    return std::nullopt;
  }
  for (unsigned char c : url)
    if (c <= 0x20 || c >= 0x7f) {
      problem = "must not contain spaces, control or non-ASCII characters (percent-encode them)";
      return std::nullopt;
    }
  CallbackUrl u;
  const std::string low = lower(url);
  std::size_t rest = 0;
  if (low.rfind("http://", 0) == 0) u.scheme = "http", rest = 7, u.port = 80;
  else if (low.rfind("https://", 0) == 0) u.scheme = "https", rest = 8, u.port = 443;
  else {
    problem = "only http:// and https:// URLs are called back";
    return std::nullopt;
  }
  const std::size_t end = url.find_first_of("/?#", rest);
  const std::string authority = url.substr(rest, end == std::string::npos ? std::string::npos : end - rest);
  if (authority.find('@') != std::string::npos) {
    problem = "must not carry user information (user:password@)";
    return std::nullopt;
  }
  std::string host = authority, port;
  if (!host.empty() && host[0] == '[') {
    const auto close = host.find(']');
    if (close == std::string::npos) {
      problem = "has an unclosed [IPv6] host";
      return std::nullopt;
    }
    port = host.substr(close + 1);
    host = host.substr(1, close - 1);
    if (!port.empty() && port[0] != ':') {
      problem = "has text after its [IPv6] host";
      return std::nullopt;
    }
    if (!port.empty()) port = port.substr(1);
  } else if (const auto colon = host.rfind(':'); colon != std::string::npos) {
    port = host.substr(colon + 1);
    host = host.substr(0, colon);
    if (host.find(':') != std::string::npos) {
      problem = "IPv6 hosts go in brackets";
      return std::nullopt;
    }
  }
  host = lower(host);
  if (!valid_host_name(host)) {
    problem = "has no valid host";
    return std::nullopt;
  }
  if (!port.empty()) {
    if (port.size() > 5 || !std::all_of(port.begin(), port.end(), ::isdigit) || std::stoi(port) < 1 ||
        std::stoi(port) > 65535) {
      problem = "has an invalid port";
      return std::nullopt;
    }
    u.port = std::stoi(port);
  }
  u.host = host;
  std::string path = end == std::string::npos ? "/" : url.substr(end);
  if (const auto hash = path.find('#'); hash != std::string::npos) path.erase(hash);
  u.path = path.empty() || path[0] != '/' ? "/" + path : path;

  const bool allowed = policy.allowed_hosts.empty()
                           ? is_loopback_host(host)
                           : std::any_of(policy.allowed_hosts.begin(), policy.allowed_hosts.end(),
                                         [&](const std::string& h) { return lower(h) == host; });
  if (!allowed) {
    problem = "the host " + host + " is not one this service calls back (" +
              (policy.allowed_hosts.empty() ? std::string("loopback only")
                                            : "allowed: " + std::to_string(policy.allowed_hosts.size()) + " host(s)") +
              "; the operator allows hosts with --callback-allow)";
    return std::nullopt;
  }
  return u;
}

std::vector<std::pair<std::string, std::string>> check_subscriber(const json& subscriber,
                                                                  const CallbackPolicy& policy) {
  std::vector<std::pair<std::string, std::string>> problems;
  if (!subscriber.is_object() || subscriber.empty()) {
    problems.emplace_back("/subscriber", "must be an object with successUri, inProgressUri and/or failedUri");
    return problems;
  }
  for (auto it = subscriber.begin(); it != subscriber.end(); ++it) {
    const std::string at = "/subscriber/" + it.key();
    if (std::find(std::begin(kKinds), std::end(kKinds), it.key()) == std::end(kKinds)) {
      problems.emplace_back(at, "unknown member (successUri, inProgressUri, failedUri)");
      continue;
    }
    if (!it->is_string()) {
      problems.emplace_back(at, "must be a URL string");
      continue;
    }
    std::string why;
    if (!parse_callback_url(it->get<std::string>(), policy, why)) problems.emplace_back(at, why);
  }
  return problems;
}

CallbackNotifier::CallbackNotifier(CallbackPolicy policy, StatusSource status_of)
    : policy_(std::move(policy)), status_of_(std::move(status_of)) {}

CallbackNotifier::~CallbackNotifier() { stop(); }

void CallbackNotifier::track(const std::string& job_id, const json& subscriber) {
  if (!subscriber.is_object() || subscriber.empty()) return;
  std::lock_guard<std::mutex> lock(mutex_);
  tracked_.emplace(job_id, Tracked{subscriber, "", -1});
  cv_.notify_all();
}

void CallbackNotifier::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (thread_.joinable() || stopping_) return;
  thread_ = std::thread([this] { loop(); });
}

void CallbackNotifier::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    if (!queue_.empty())
      jobs::log_line("callback", std::to_string(queue_.size()) + " notice(s) not delivered at shutdown");
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

CallbackNotifier::Counts CallbackNotifier::counts() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counts_;
}

void CallbackNotifier::loop() {
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(250), [&] { return stopping_; });
      if (stopping_) return;
    }
    try {
      watch_jobs();
      deliver_due();
    } catch (const std::exception& e) {
      jobs::log_line("callback", std::string("notifier: ") + e.what());
    }
  }
}

void CallbackNotifier::enqueue(const std::string& job_id, const std::string& url, const json& status) {
  Delivery d{job_id, url, status.dump(-1, ' ', false, json::error_handler_t::replace), 0, Clock::now()};
  std::lock_guard<std::mutex> lock(mutex_);
  queue_.push_back(std::move(d));
}

void CallbackNotifier::watch_jobs() {
  std::map<std::string, Tracked> jobs;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs = tracked_;
  }
  for (auto& [id, t] : jobs) {
    const std::optional<json> status = status_of_(id);
    if (!status) {  // removed: nothing more to tell
      std::lock_guard<std::mutex> lock(mutex_);
      tracked_.erase(id);
      continue;
    }
    const std::string s = status->value("status", "");
    const int step = status->value("progress", 0) / 10;
    const std::string in_progress = t.subscriber.value("inProgressUri", "");
    bool changed = false;
    if (s == "running" && (t.last_status != "running" || step > t.last_progress_step)) {
      if (!in_progress.empty()) enqueue(id, in_progress, *status);
      t.last_progress_step = step;
      changed = true;
    }
    const bool final = s == "successful" || s == "failed" || s == "dismissed";
    if (final) {
      const std::string url = t.subscriber.value(s == "successful" ? "successUri" : "failedUri", "");
      if (!url.empty()) enqueue(id, url, *status);
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (final) tracked_.erase(id);
    else if (changed || s != t.last_status) {
      auto it = tracked_.find(id);
      if (it != tracked_.end()) {
        it->second.last_status = s;
        it->second.last_progress_step = t.last_progress_step;
      }
    }
  }
}

bool CallbackNotifier::post(const Delivery& d, std::string& error) const {
  std::string why;
  const auto url = parse_callback_url(d.url, policy_, why);  // the policy of now, not of submission
  if (!url) {
    error = why;
    return false;
  }
  if (policy_.allowed_hosts.empty() && !resolves_to_loopback_only(url->host)) {
    error = url->host + " does not resolve to loopback addresses only";
    return false;
  }
  httplib::Client client(url->origin());
  const auto seconds = static_cast<time_t>(std::max(1.0, std::ceil(policy_.timeout_seconds)));
  client.set_connection_timeout(seconds, 0);
  client.set_read_timeout(seconds, 0);
  client.set_write_timeout(seconds, 0);
  client.set_follow_location(false);
  auto res = client.Post(url->path.c_str(), {{"User-Agent", "sphdrop-callback"}}, d.body, "application/json");
  if (!res) {
    error = "connection failed (" + httplib::to_string(res.error()) + ")";
    return false;
  }
  if (res->status < 200 || res->status >= 300) {
    error = "answered HTTP " + std::to_string(res->status);
    return false;
  }
  return true;
}

void CallbackNotifier::deliver_due() {
  std::vector<Delivery> due;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = Clock::now();
    auto split = std::stable_partition(queue_.begin(), queue_.end(), [&](const Delivery& d) { return d.due > now; });
    due.assign(std::make_move_iterator(split), std::make_move_iterator(queue_.end()));
    queue_.erase(split, queue_.end());
  }
  for (auto& d : due) {
    std::string error;
    const bool ok = post(d, error);
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_.attempts;
    ++d.attempt;
    if (ok) {
      ++counts_.delivered;
      jobs::log_line("callback", d.job_id + " delivered to " + d.url + " (attempt " + std::to_string(d.attempt) + ")");
    } else if (d.attempt >= policy_.max_attempts) {
      ++counts_.abandoned;
      jobs::log_line("callback", d.job_id + " to " + d.url + " abandoned after " + std::to_string(d.attempt) +
                                     " attempts: " + error);
    } else {
      const double wait = policy_.first_retry_seconds * std::pow(2.0, d.attempt - 1);
      d.due = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait));
      jobs::log_line("callback", d.job_id + " to " + d.url + " failed (" + error + "); retry in " +
                                     std::to_string(wait) + " s");
      queue_.push_back(std::move(d));
    }
  }
}

}  // namespace sphdrop::server
