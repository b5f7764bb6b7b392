#include "server/auth.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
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

TokenSet::Entry TokenSet::parse_line(const std::string& line, std::size_t index) {
  std::istringstream fields(line);
  Entry e;
  fields >> e.token;
  e.principal.name = "token-" + std::to_string(index + 1);
  for (std::string f; fields >> f;) {
    if (f == "admin") {
      e.principal.admin = true;
    } else if (f.rfind("name=", 0) == 0) {
      const std::string name = f.substr(5);
      const bool ok = !name.empty() && name.size() <= 64 &&
                      std::all_of(name.begin(), name.end(), [](unsigned char c) {
                        return std::isalnum(c) || c == '.' || c == '_' || c == '-';
                      });
      if (!ok) throw std::invalid_argument("name= needs 1 to 64 letters, digits, '.', '_' or '-'");
      e.principal.name = name;
    } else {
      throw std::invalid_argument("unknown field '" + f + "' (a line is TOKEN [name=NAME] [admin])");
    }
  }
  return e;
}

TokenSet TokenSet::from_tokens(const std::vector<std::string>& lines) {
  TokenSet t;
  for (const auto& l : lines) {
    const std::string line = trim(l);
    if (!line.empty()) t.tokens_.push_back(parse_line(line, t.tokens_.size()));
  }
  return t;
}

TokenSet TokenSet::from_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read token file " + file.string());
  TokenSet t;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    try {
      t.tokens_.push_back(parse_line(line, t.tokens_.size()));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("token file " + file.string() + " line " + std::to_string(number) +
                               ": " + e.what());
    }
  }
  if (t.tokens_.empty()) throw std::runtime_error("token file " + file.string() + " has no token");
  return t;
}

std::optional<Principal> TokenSet::identify(const std::string& authorization) const {
  static const std::string scheme = "bearer ";
  if (authorization.size() <= scheme.size()) return std::nullopt;
  for (size_t i = 0; i < scheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != scheme[i]) return std::nullopt;
  const std::string presented = trim(authorization.substr(scheme.size()));
  std::optional<Principal> who;
  for (const auto& e : tokens_)  // no early exit: every token is compared
    if (constant_time_equal(presented, e.token) && !who) who = e.principal;
  return who;
}

std::optional<std::string> TokenSet::authenticate(const std::string& authorization) const {
  if (auto p = identify(authorization)) return p->name;
  return std::nullopt;
}

}  // namespace sphdrop::server
