#include "server/metrics.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sphdrop::server {

namespace prom {

std::string label(const std::string& value) {
  std::string out;
  for (char c : value) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[32];
  if (v == std::floor(v) && std::fabs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int digits = 6; digits <= 17; ++digits) {  // the shortest form that reads back exactly
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string family(const std::string& name, const std::string& type, const std::string& help) {
  std::string h;
  for (char c : help) h += c == '\n' ? std::string("\\n") : c == '\\' ? std::string("\\\\") : std::string(1, c);
  return "# HELP " + name + " " + h + "\n# TYPE " + name + " " + type + "\n";
}

}  // namespace prom

void HttpMetrics::observe(const std::string& route, const std::string& method, int status,
                          double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{route, method, status}];
  Latency& l = latency_[{route, method}];
  for (std::size_t i = 0; i < kBuckets.size(); ++i)
    if (seconds <= kBuckets[i]) {
      ++l.buckets[i];
      break;
    }
  ++l.count;
  l.sum += seconds;
}

void HttpMetrics::write(std::string& out) const {
  std::lock_guard<std::mutex> lock(mutex_);
  out += prom::family("sphdrop_http_requests_total", "counter",
                      "HTTP requests answered, by route template, method and status.");
  for (const auto& [key, n] : requests_) {
    const auto& [route, method, status] = key;
    out += "sphdrop_http_requests_total{route=\"" + prom::label(route) + "\",method=\"" +
           prom::label(method) + "\",status=\"" + std::to_string(status) + "\"} " +
           prom::number(static_cast<double>(n)) + "\n";
  }
  const std::string name = "sphdrop_http_request_duration_seconds";
  out += prom::family(name, "histogram",
                      "Time from a request's parsed head to its response written, by route and method.");
  for (const auto& [key, l] : latency_) {
    const std::string labels =
        "route=\"" + prom::label(key.first) + "\",method=\"" + prom::label(key.second) + "\"";
    long cumulative = 0;
    for (std::size_t i = 0; i < kBuckets.size(); ++i) {
      cumulative += l.buckets[i];
      out += name + "_bucket{" + labels + ",le=\"" + prom::number(kBuckets[i]) + "\"} " +
             prom::number(static_cast<double>(cumulative)) + "\n";
    }
    out += name + "_bucket{" + labels + ",le=\"+Inf\"} " + prom::number(static_cast<double>(l.count)) + "\n";
    out += name + "_sum{" + labels + "} " + prom::number(l.sum) + "\n";
    out += name + "_count{" + labels + "} " + prom::number(static_cast<double>(l.count)) + "\n";
  }
}

}  // namespace sphdrop::server
