#include "server/http_util.h"

#include "server/documents.h"

#include <algorithm>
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

std::optional<std::int64_t> parse_rfc3339(const std::string& s, bool* fraction) {
  // YYYY-MM-DDTHH:MM:SS[.fff...](Z|+HH:MM|-HH:MM); 't' and 'z' are allowed (RFC 3339 5.6)
  auto digits = [&](size_t at, size_t n, int& out) {
    if (at + n > s.size()) return false;
    out = 0;
    for (size_t i = at; i < at + n; ++i) {
      if (s[i] < '0' || s[i] > '9') return false;
      out = out * 10 + (s[i] - '0');
    }
    return true;
  };
  int year, mon, day, hour, min, sec;
  if (s.size() < 20 || !digits(0, 4, year) || s[4] != '-' || !digits(5, 2, mon) || s[7] != '-' ||
      !digits(8, 2, day) || (s[10] != 'T' && s[10] != 't') || !digits(11, 2, hour) || s[13] != ':' ||
      !digits(14, 2, min) || s[16] != ':' || !digits(17, 2, sec))
    return std::nullopt;
  static const int days_in[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (mon < 1 || mon > 12 || day < 1 || day > days_in[mon - 1] || (mon == 2 && day == 29 && !leap) ||
      hour > 23 || min > 59 || sec > 60)
    return std::nullopt;
  size_t i = 19;
  int millis = 0;
  if (fraction) *fraction = false;
  if (i < s.size() && s[i] == '.') {
    size_t n = 0;
    for (++i; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i, ++n)
      if (n < 3) millis = millis * 10 + (s[i] - '0');
    if (n == 0 || n > 9) return std::nullopt;
    for (; n < 3; ++n) millis *= 10;
    if (fraction) *fraction = true;
  }
  int offset_min = 0;
  if (i + 1 == s.size() && (s[i] == 'Z' || s[i] == 'z')) {
  } else if (i + 6 == s.size() && (s[i] == '+' || s[i] == '-') && s[i + 3] == ':') {
    int oh, om;
    if (!digits(i + 1, 2, oh) || !digits(i + 4, 2, om) || oh > 23 || om > 59) return std::nullopt;
    offset_min = (s[i] == '+' ? 1 : -1) * (oh * 60 + om);
  } else {
    return std::nullopt;
  }
  // days since 1970-01-01 (civil calendar, proleptic Gregorian)
  const int y = year - (mon <= 2);
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (mon + (mon > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const std::int64_t days = static_cast<std::int64_t>(era) * 146097 + doe - 719468;
  const std::int64_t seconds = days * 86400 + hour * 3600 + min * 60 + std::min(sec, 59) - offset_min * 60;
  return seconds * 1000 + millis;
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
