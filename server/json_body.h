// Request bodies as JSON, parsed under a nesting limit: a document deeper than the limit is
// refused before any tree is built (one SAX pass that only counts), so that no later recursive
// walk (copy, dump, validation) can exhaust the stack (issue 9, #1: 4·10^4 nested objects
// crashed the server).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace sphdrop::server {

using nlohmann::json;

struct JsonBodyError {
  bool too_deep = false;  // else: not JSON (syntax, or a number out of range)
  std::string detail;     // for the problem's detail
  std::string pointer;    // RFC 6901 pointer to the value that went too deep; "" otherwise
  std::string pointer_detail;
};

/// Parses `text` into `out`; false (and `error` filled in) when it is not JSON or nests arrays
/// and objects deeper than `max_depth` levels ({"a": [1]} has 2).
bool parse_json_body(const std::string& text, std::size_t max_depth, json& out, JsonBodyError& error);

}  // namespace sphdrop::server
