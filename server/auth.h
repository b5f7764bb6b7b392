// Optional bearer-token authentication (--token-file): one token per line, '#' comments.
// Tokens are compared in constant time and never logged; a request is identified in logs and
// idempotency scopes only by the token's line name ("token-3").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sphdrop::server {

class TokenSet {
 public:
  TokenSet() = default;
  /// Reads the file; throws std::runtime_error when unreadable or without any token.
  static TokenSet from_file(const std::filesystem::path& file);
  static TokenSet from_tokens(std::vector<std::string> tokens);

  bool enabled() const { return !tokens_.empty(); }
  /// The principal name of the matching token, from an `Authorization` header value
  /// ("Bearer <token>"); nothing when absent, malformed or unknown.
  std::optional<std::string> authenticate(const std::string& authorization) const;

 private:
  std::vector<std::string> tokens_;
};

/// Compares in time that depends only on the lengths, never on where the bytes differ.
bool constant_time_equal(const std::string& a, const std::string& b);

}  // namespace sphdrop::server
