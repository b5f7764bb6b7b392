// A parameter study as one document: a base run configuration and the points to run, given as
// a list of override sets, a grid, or both (each listed point crossed with the grid):
//   {"base": {...run configuration...},
//    "points": [{"kernel.adke.k": 0.9, "kernel.adke.sensitivity": 0.6}, ...],
//    "vary": {"fluid.shear_viscosity": [0.5, 1, 2]}}
// Keys are the schema's dotted paths. JSON objects are unordered, so keys run in alphabetical
// order: the listed points' keys, then the grid's (whose first key varies slowest). The same document
// drives `sphdrop sweep` and the service's `sph-drop-sweep` process; every point is validated
// as a whole run configuration.
#pragma once

#include "core/config/schema.h"

#include <string>
#include <vector>

namespace sphdrop::sweep {

using config::json;

struct SweepPoint {
  json values = json::object();  // varied key -> value, in the plan's key order
  json config;                   // the normalised run configuration of this point
  std::string label;             // "kernel.adke.k=0.9, kernel.adke.sensitivity=0.6"
  std::string name;              // "p01": folder name, unique and ordered within the sweep
  json origins = json::object(); // varied key -> pointer of its value in the sweep document
};

struct SweepPlan {
  json base;                      // the normalised base configuration
  std::vector<std::string> keys;  // varied keys: the listed points', then the grid's
  std::vector<SweepPoint> points;
};

/// Checks and expands a sweep document. Problems (unknown keys, bad values in the base or in a
/// point, empty lists, more than `max_points` points) are reported all at once with JSON
/// pointers under `pointer_prefix` ("/inputs" in the service): "/base/time/steps",
/// "/vary/fluid.shear_viscosity/2", "/points/1/kernel.adke.k". Throws config::ConfigError.
SweepPlan plan_sweep(const json& document, std::size_t max_points,
                     const std::string& pointer_prefix = "");

/// Same checks; returns the problems (empty when the document is valid).
std::vector<config::Problem> check_sweep(const json& document, std::size_t max_points,
                                         const std::string& pointer_prefix = "");

/// Adds one `--vary key=v1,v2,...` option to a document's "vary" (each value parsed as JSON
/// when it parses, else taken as a string). Throws config::ConfigError naming the option.
void add_vary_option(json& document, const std::string& option);

/// True for a sweep document (an object with "base", "points" or "vary"), false for a plain
/// run configuration (which `sphdrop sweep` takes as the base).
bool is_sweep_document(const json& document);

/// A value as written in labels and CSV cells: numbers in shortest form, strings bare.
std::string value_text(const json& value);

}  // namespace sphdrop::sweep
