#include "server/auth.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <stdexcept>

namespace sphdrop::server {

namespace {
std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}
}  // namespace

bool constant_time_equal(const std::string& a, const std::string& b) {
  // Walk the longer length in full and fold the length difference in, so neither the content
  // nor a common prefix changes the time taken.
  const size_t n = std::max(a.size(), b.size());
  unsigned char diff = static_cast<unsigned char>(a.size() != b.size());
  for (size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff = static_cast<unsigned char>(diff | (x ^ y));
  }
  return diff == 0;
}

TokenSet TokenSet::from_tokens(std::vector<std::string> tokens) {
  TokenSet t;
  for (auto& tok : tokens)
    if (!tok.empty()) t.tokens_.push_back(std::move(tok));
  return t;
}

TokenSet TokenSet::from_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read token file " + file.string());
  std::vector<std::string> tokens;
  std::string line;
  while (std::getline(in, line)) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    if (line.find_first_of(" \t") != std::string::npos)
      throw std::runtime_error("token file " + file.string() + ": a token contains whitespace");
    tokens.push_back(line);
  }
  if (tokens.empty()) throw std::runtime_error("token file " + file.string() + " has no token");
  return from_tokens(std::move(tokens));
}

std::optional<std::string> TokenSet::authenticate(const std::string& authorization) const {
  static const std::string scheme = "bearer ";
  if (authorization.size() <= scheme.size()) return std::nullopt;
  for (size_t i = 0; i < scheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != scheme[i]) return std::nullopt;
  const std::string presented = trim(authorization.substr(scheme.size()));
  std::optional<std::string> who;
  for (size_t i = 0; i < tokens_.size(); ++i)  // no early exit: every token is compared
    if (constant_time_equal(presented, tokens_[i]) && !who) who = "token-" + std::to_string(i + 1);
  return who;
}

}  // namespace sphdrop::server
