// The run-configuration schema: every key of a sphdrop run is declared once here, with its
// type, default, bounds and description. The same table validates `sphdrop run CONFIG.json`,
// the HTTP submit body, `--set key.path=value` overrides, generates the JSON Schema served as the
// OGC process description and the configuration reference in the README.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace sphdrop::config {

using nlohmann::json;

enum class Kind {
  Number,          // finite double within [min, max]
  Integer,         // integer within [min, max]
  Boolean,
  Enum,            // one of `choices`
  OptionalString,  // null or a non-empty string
  IntArray,        // array of integers, length in [min_items, max_items], each in [min, max]
  OptionalNumberArray,  // null or an array of exactly `min_items` finite numbers
};

struct Param {
  std::string path;  // dotted: "kernel.adke.k"
  Kind kind = Kind::Number;
  json default_value;
  std::string description;
  double min = -1e308;
  double max = 1e308;
  bool exclusive_min = false;
  std::vector<std::string> choices;  // Enum
  int min_items = 0;                 // arrays
  int max_items = 0;
};

/// One validation problem: a JSON pointer into the configuration ("/kernel/adke/k") and why.
struct Problem {
  std::string pointer;
  std::string detail;
};

/// Raised when a configuration is invalid; carries every problem found, not just the first.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<Problem> problems);
  const std::vector<Problem>& problems() const { return problems_; }

 private:
  std::vector<Problem> problems_;
};

/// The table of all parameters, in documentation order.
const std::vector<Param>& parameters();

/// Finds a parameter by dotted path; nullptr if unknown.
const Param* find_parameter(const std::string& path);

/// The result of validating a document once: its problems, and when there are none the
/// normalised document (every default filled in, integers as integers).
struct Checked {
  std::vector<Problem> problems;
  json normalised;
  bool valid() const { return problems.empty(); }
};
/// Validates `input` (types, bounds, unknown keys, cross-field rules) once. `pointer_prefix` is
/// prepended to the problems' pointers (the server uses "/inputs").
Checked check(const json& input, const std::string& pointer_prefix = "");

/// `doc` with every key it lacks set to its default; no validation (for documents that were
/// normalised before, e.g. by an older version that had fewer keys).
json with_defaults(const json& doc);

/// Validates `input` against the schema (types, bounds, unknown keys, cross-field rules) and
/// returns the normalised document with every default filled in. Throws ConfigError listing
/// all problems. `pointer_prefix` is prepended to pointers (the server uses "/inputs").
json normalise(const json& input, const std::string& pointer_prefix = "");

/// Same checks, but returns the problems instead of throwing (empty when valid).
std::vector<Problem> validate(const json& input, const std::string& pointer_prefix = "");

/// The default configuration (all defaults).
json defaults();

/// Applies `key.path=value` to `doc`; the value is parsed as JSON when it parses, else taken
/// as a string. Throws ConfigError naming the key when the key is unknown.
void apply_override(json& doc, const std::string& assignment);

/// A JSON Schema (draft 2020-12) describing the configuration, generated from the table.
json json_schema();

/// A Markdown table documenting every key (path, type, default, bounds, description).
std::string markdown_reference();

/// Reads a JSON file; throws std::runtime_error with the file name and the parse error.
json read_json_file(const std::string& path);

}  // namespace sphdrop::config
