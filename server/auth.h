// Optional bearer-token authentication (--token-file): one token per line, '#' comments, each
// line `TOKEN [name=NAME] [admin]`. A token's principal owns the jobs submitted with it: NAME,
// or "token-N" after its line among the tokens when no name is given (give names, so that
// editing the file does not hand jobs to someone else). Several tokens may share a name (key
// rotation). `admin` lets that token see and act on every principal's jobs. Tokens are
// compared in constant time and never logged; logs and idempotency scopes name the principal.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sphdrop::server {

/// Who a request comes from.
struct Principal {
  std::string name;
  bool admin = false;
};

class TokenSet {
 public:
  TokenSet() = default;
  /// Reads the file; throws std::runtime_error naming the line when unreadable, malformed or
  /// without any token.
  static TokenSet from_file(const std::filesystem::path& file);
  /// Each entry is a line of the file format; empty entries are skipped.
  static TokenSet from_tokens(const std::vector<std::string>& lines);

  bool enabled() const { return !tokens_.empty(); }
  /// The principal of the matching token, from an `Authorization` header value
  /// ("Bearer <token>"); nothing when absent, malformed or unknown.
  std::optional<Principal> identify(const std::string& authorization) const;
  /// identify()'s principal name.
  std::optional<std::string> authenticate(const std::string& authorization) const;

 private:
  struct Entry {
    std::string token;
    Principal principal;
  };
  /// Parses one non-comment line (the `index`-th token); throws std::invalid_argument.
  static Entry parse_line(const std::string& line, std::size_t index);
  std::vector<Entry> tokens_;
};

/// Compares in time that depends only on the lengths, never on where the bytes differ.
bool constant_time_equal(const std::string& a, const std::string& b);

}  // namespace sphdrop::server
