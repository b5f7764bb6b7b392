#include "server/http_util.h"

#include "server/documents.h"

#include <cctype>
#include <cstdio>

namespace sphdrop::server {

std::string to_text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string ogc_type(const char* name) { return std::string(ogc::kExceptions) + name; }
std::string our_type(const char* name) { return std::string("/problems/") + name; }

std::string loggable(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 300)) {
    if (c < 0x20 || c == 0x7f || c == '"' || c == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return s.size() > 300 ? out + "..." : out;
}

void send_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(to_text(body), kJson);
}

void send_problem(httplib::Response& res, int status, const std::string& type,
                  const std::string& title, const std::string& detail,
                  const std::string& instance, const json& extra) {
  json p = {{"type", type}, {"title", title}, {"status", status}, {"detail", detail}};
  if (!instance.empty()) p["instance"] = instance;
  if (extra.is_object()) p.update(extra);
  res.status = status;
  res.set_content(to_text(p), kProblem);
}

httplib::Ranges& ranges_of(const httplib::Request& req) {
  return const_cast<httplib::Ranges&>(req.ranges);
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::optional<long long> parse_integer(const std::string& s) {
  if (s.empty() || s.size() > 18) return std::nullopt;
  long long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return out;
}

json pointer_errors(const std::vector<config::Problem>& problems) {
  json errors = json::array();
  for (const auto& p : problems) errors.push_back({{"pointer", p.pointer}, {"detail", p.detail}});
  return errors;
}

}  // namespace sphdrop::server
