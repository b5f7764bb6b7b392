// Callbacks (OGC API - Processes `subscriber`): the execute request names up to three URLs,
// and the service POSTs the job's status document to inProgressUri when the job starts and as
// it progresses (every 10 points), to successUri when it succeeds and to failedUri when it
// fails or is dismissed. Deliveries run on the notifier's own thread (never a worker's or an
// HTTP thread), with retries and exponential back-off; at least once, so a receiver may see a
// notice twice (after a restart). Only http(s) URLs to allowed hosts: loopback only unless the
// operator names hosts (`sphdrop serve --callback-allow HOSTS`), so a client cannot make the
// service send requests into the operator's network.
#pragma once

#include "jobs/job.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace sphdrop::server {

using nlohmann::json;

/// Who may be called back.
struct CallbackPolicy {
  std::vector<std::string> allowed_hosts;  // empty: loopback only (localhost, 127.0.0.0/8, ::1)
  int max_attempts = 5;                    // per notice
  double first_retry_seconds = 1.0;        // then doubling
  double timeout_seconds = 5.0;            // connect and read, per attempt
};

/// A checked callback URL.
struct CallbackUrl {
  std::string scheme, host, path;  // path with query
  int port = 0;
  std::string origin() const;      // "http://host:port"
};

/// Parses and checks one URL against the policy; the problem text when it is refused.
std::optional<CallbackUrl> parse_callback_url(const std::string& url, const CallbackPolicy& policy,
                                              std::string& problem);

/// Checks an execute request's `subscriber` member; problems as (pointer, detail) pairs.
std::vector<std::pair<std::string, std::string>> check_subscriber(const json& subscriber,
                                                                  const CallbackPolicy& policy);

class CallbackNotifier {
 public:
  /// `status_of(id)`: the job's current status document, or nothing when it is gone.
  using StatusSource = std::function<std::optional<json>(const std::string& job_id)>;

  CallbackNotifier(CallbackPolicy policy, StatusSource status_of);
  ~CallbackNotifier();
  CallbackNotifier(const CallbackNotifier&) = delete;
  CallbackNotifier& operator=(const CallbackNotifier&) = delete;

  /// Follows a job that has a subscriber (from its execute request); idempotent.
  void track(const std::string& job_id, const json& subscriber);
  void start();
  /// Stops the thread; notices not yet delivered are dropped (logged).
  void stop();

  /// Deliveries made so far (for tests and /service-info): attempts and successes.
  struct Counts {
    long attempts = 0, delivered = 0, abandoned = 0;
  };
  Counts counts() const;

 private:
  using Clock = std::chrono::steady_clock;
  struct Tracked {
    json subscriber;
    std::string last_status;
    int last_progress_step = -1;  // progress / 10 last reported to inProgressUri
  };
  struct Delivery {
    std::string job_id, url, body;
    int attempt = 0;
    Clock::time_point due;
  };
  void loop();
  void watch_jobs();
  void deliver_due();
  void enqueue(const std::string& job_id, const std::string& url, const json& status);
  bool post(const Delivery& d, std::string& error) const;

  CallbackPolicy policy_;
  StatusSource status_of_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::map<std::string, Tracked> tracked_;
  std::vector<Delivery> queue_;
  Counts counts_;
  std::thread thread_;
};

}  // namespace sphdrop::server
