// Small helpers every route group shares: problem+json and JSON answers, printable log text of
// client-controlled strings, strict integer parsing, JSON-pointer tokens.
#pragma once

#include "core/config/schema.h"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sphdrop::server {

using nlohmann::json;

constexpr const char* kJson = "application/json";
constexpr const char* kProblem = "application/problem+json";

/// Compact JSON; invalid UTF-8 from clients is replaced, never thrown on.
std::string to_text(const json& j);

/// An OGC exception type URI (no-such-job, ...) and one of ours (/problems/<name>).
std::string ogc_type(const char* name);
std::string our_type(const char* name);

/// Printable form of client-controlled text for log lines and details (no control bytes,
/// quotes or backslashes; at most 300 characters).
std::string loggable(const std::string& s);

void send_json(httplib::Response& res, int status, const json& body);
void send_problem(httplib::Response& res, int status, const std::string& type,
                  const std::string& title, const std::string& detail,
                  const std::string& instance = "", const json& extra = json());

/// cpp-httplib applies `req.ranges` to whatever body the handler produced, including error
/// documents and JSON. The Request object is owned (non-const) by the library; the handler API
/// only exposes it as const, so ranges are normalised or dropped through const_cast.
httplib::Ranges& ranges_of(const httplib::Request& req);

std::string lower(std::string s);
/// Without leading and trailing blanks and tabs.
std::string trim(const std::string& s);
/// A non-negative decimal integer of at most 18 digits, nothing else.
std::optional<long long> parse_integer(const std::string& s);

/// An RFC 3339 date-time ("2025-01-01T10:00:00Z", "2025-01-01T11:00:00.250+01:00") as
/// milliseconds since the Unix epoch; `fraction` tells whether it had fractional seconds.
std::optional<std::int64_t> parse_rfc3339(const std::string& s, bool* fraction = nullptr);

/// RFC 6901 escaping of one reference token.
std::string pointer_token(const std::string& key);
/// The `errors` member of a 400 problem: [{"pointer", "detail"}].
json pointer_errors(const std::vector<config::Problem>& problems);

}  // namespace sphdrop::server
