// Prometheus text exposition (format 0.0.4) of the service: HTTP requests by route template,
// method and status with a latency histogram, connections, jobs by status, queue depth,
// workers and the simulation step rate. Label values are route templates and fixed words only,
// never client text, so the number of series stays bounded.
#pragma once

#include <array>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace sphdrop::server {

class HttpMetrics {
 public:
  /// Upper bounds (seconds) of the latency histogram's buckets; +Inf follows.
  static constexpr std::array<double, 14> kBuckets = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
                                                      0.05,   0.1,   0.25,   0.5,   1,    2.5,
                                                      5,      10};

  /// One answered request. `route` is a route template ("/jobs/{jobID}") or "unmatched".
  void observe(const std::string& route, const std::string& method, int status, double seconds);
  /// Appends the request families.
  void write(std::string& out) const;

 private:
  struct Latency {
    std::array<long, kBuckets.size()> buckets{};  // not cumulative; summed when written
    long count = 0;
    double sum = 0;
  };
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, long> requests_;  // route, method, status
  std::map<std::pair<std::string, std::string>, Latency> latency_;      // route, method
};

/// Exposition-format helpers.
namespace prom {
/// A label value with \, " and newline escaped.
std::string label(const std::string& value);
/// A sample value: integers exactly, others with up to 17 significant digits; NaN, +Inf, -Inf.
std::string number(double v);
/// "# HELP name text\n# TYPE name type\n"
std::string family(const std::string& name, const std::string& type, const std::string& help);
}  // namespace prom

}  // namespace sphdrop::server
