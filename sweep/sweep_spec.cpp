#include "sweep/sweep_spec.h"

#include <algorithm>

namespace sphdrop::sweep {
namespace {

using config::Problem;

/// "/kernel/adke/k" for "kernel.adke.k" (schema keys hold no '/' or '~').
std::string config_pointer(const std::string& key) {
  std::string p = "/" + key;
  std::replace(p.begin(), p.end(), '.', '/');
  return p;
}

void set_key(json& doc, const std::string& key, const json& value) {
  doc[json::json_pointer(config_pointer(key))] = value;
}

/// Where a point's overrides came from, for error pointers.
struct Source {
  std::string location;  // "/points/1" or "/vary"
  json values;           // key -> value
  json origins = json::object();  // key -> pointer of the value in the document
};

class Checker {
 public:
  Checker(const json& doc, std::size_t max_points, std::string prefix)
      : doc_(doc), max_(max_points), prefix_(std::move(prefix)) {}

  std::vector<Problem> run(SweepPlan* plan) {
    if (!doc_.is_object()) return {{prefix_, "must be an object {\"base\", \"points\", \"vary\"}"}};
    for (auto it = doc_.begin(); it != doc_.end(); ++it)
      if (it.key() != "base" && it.key() != "points" && it.key() != "vary")
        add(prefix_ + "/" + escape(it.key()), "unknown member (base, points, vary)");
    check_base();
    check_points();
    check_vary();
    if (!problems_.empty()) return problems_;
    if (!doc_.contains("points") && !doc_.contains("vary"))
      return {{prefix_, "nothing to sweep: give \"points\" (override sets) or \"vary\" (a grid)"}};
    const std::size_t count = point_count();
    if (count > max_) {
      add(prefix_, std::to_string(count) + " points exceed the limit of " + std::to_string(max_));
      return problems_;
    }
    expand(plan);
    return problems_;
  }

 private:
  static std::string escape(const std::string& key) {
    std::string out;
    for (char c : key) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
    return out;
  }
  void add(std::string pointer, std::string detail) {
    problems_.push_back({std::move(pointer), std::move(detail)});
  }

  void check_base() {
    base_ = doc_.value("base", json::object());
    if (!base_.is_object()) return add(prefix_ + "/base", "must be a run configuration object");
    for (auto& p : config::validate(base_, prefix_ + "/base")) problems_.push_back(std::move(p));
  }

  /// A known key whose single value, on top of the base, makes a valid configuration.
  void check_value(const std::string& key, const json& value, const std::string& pointer) {
    if (!config::find_parameter(key)) return add(pointer, "unknown key " + key);
    if (!base_.is_object()) return;
    json doc = base_;
    set_key(doc, key, value);
    const std::string own = config_pointer(key);
    for (const auto& p : config::validate(doc))
      if (p.pointer.rfind(own, 0) == 0) add(pointer, p.detail);
  }

  void check_points() {
    if (!doc_.contains("points")) return;
    const json& points = doc_["points"];
    const std::string where = prefix_ + "/points";
    if (!points.is_array() || points.empty()) return add(where, "must be a non-empty array of override objects");
    if (points.size() > max_) return add(where, std::to_string(points.size()) + " points exceed the limit of " + std::to_string(max_));
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string at = where + "/" + std::to_string(i);
      if (!points[i].is_object()) {
        add(at, "must be an object of key -> value");
        continue;
      }
      for (auto it = points[i].begin(); it != points[i].end(); ++it) {
        check_value(it.key(), *it, at + "/" + escape(it.key()));
        if (doc_.contains("vary") && doc_["vary"].is_object() && doc_["vary"].contains(it.key()))
          add(at + "/" + escape(it.key()), "also in \"vary\"; give each key in one of them");
      }
    }
  }

  void check_vary() {
    if (!doc_.contains("vary")) return;
    const json& vary = doc_["vary"];
    const std::string where = prefix_ + "/vary";
    if (!vary.is_object() || vary.empty()) return add(where, "must be a non-empty object of key -> [values]");
    for (auto it = vary.begin(); it != vary.end(); ++it) {
      const std::string at = where + "/" + escape(it.key());
      if (!config::find_parameter(it.key())) {
        add(at, "unknown key " + it.key());
        continue;
      }
      if (!it->is_array() || it->empty()) {
        add(at, "must be a non-empty array of values");
        continue;
      }
      if (it->size() > max_) {
        add(at, std::to_string(it->size()) + " values exceed the limit of " + std::to_string(max_));
        continue;
      }
      for (std::size_t j = 0; j < it->size(); ++j) check_value(it.key(), (*it)[j], at + "/" + std::to_string(j));
    }
  }

  std::size_t point_count() const {
    std::size_t n = doc_.contains("points") ? doc_["points"].size() : 1;
    if (doc_.contains("vary"))
      for (const auto& values : doc_["vary"]) {
        n *= values.size();
        if (n > max_) return n;  // saturate: a huge grid is refused before it is expanded
      }
    return n;
  }

  /// The listed points' keys (sorted), then the grid's.
  std::vector<std::string> varied_keys() const {
    std::vector<std::string> keys;
    if (doc_.contains("points"))
      for (const auto& point : doc_["points"])
        for (auto it = point.begin(); it != point.end(); ++it) keys.push_back(it.key());
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    if (doc_.contains("vary"))
      for (auto it = doc_["vary"].begin(); it != doc_["vary"].end(); ++it) keys.push_back(it.key());
    return keys;
  }

  void expand(SweepPlan* plan) {
    std::vector<Source> sources;
    const json points = doc_.value("points", json::array({json::object()}));
    for (std::size_t i = 0; i < points.size(); ++i) {
      Source s;
      s.location = doc_.contains("points") ? prefix_ + "/points/" + std::to_string(i) : prefix_ + "/vary";
      s.values = points[i];
      for (auto it = points[i].begin(); it != points[i].end(); ++it)
        s.origins[it.key()] = s.location + "/" + escape(it.key());
      sources.push_back(std::move(s));
    }
    if (doc_.contains("vary"))
      for (auto it = doc_["vary"].begin(); it != doc_["vary"].end(); ++it) {
        std::vector<Source> crossed;
        for (const auto& s : sources)
          for (std::size_t j = 0; j < it->size(); ++j) {
            Source c = s;
            c.values[it.key()] = (*it)[j];
            c.origins[it.key()] = prefix_ + "/vary/" + escape(it.key()) + "/" + std::to_string(j);
            crossed.push_back(std::move(c));
          }
        sources.swap(crossed);
      }
    SweepPlan out;
    out.base = config::normalise(base_);
    out.keys = varied_keys();
    const int width = std::max<int>(2, static_cast<int>(std::to_string(sources.size()).size()));
    for (std::size_t i = 0; i < sources.size(); ++i) {
      SweepPoint p;
      p.origins = sources[i].origins;
      json doc = base_;
      for (const auto& key : out.keys)
        if (sources[i].values.contains(key)) {
          p.values[key] = sources[i].values[key];
          set_key(doc, key, sources[i].values[key]);
          p.label += (p.label.empty() ? "" : ", ") + key + "=" + value_text(sources[i].values[key]);
        }
      const std::string number = std::to_string(i + 1);
      p.name = "p" + std::string(static_cast<std::size_t>(width) - std::min<std::size_t>(width, number.size()), '0') + number;
      const auto combined = config::validate(doc);
      for (const auto& problem : combined)  // a combination the single checks could not see
        add(sources[i].location, "point " + p.name + " (" + p.label + "): " + problem.pointer + ": " + problem.detail);
      if (combined.empty()) p.config = config::normalise(doc);
      out.points.push_back(std::move(p));
    }
    if (plan) *plan = std::move(out);
  }

  const json& doc_;
  std::size_t max_;
  std::string prefix_;
  json base_;
  std::vector<Problem> problems_;
};

/// Splits at commas outside brackets, braces and double quotes: "[20,20],[30,30]" -> two.
std::vector<std::string> split_top_level(const std::string& text) {
  std::vector<std::string> parts(1);
  int depth = 0;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '\\' && i + 1 < text.size()) parts.back() += c, parts.back() += text[++i];
      else {
        if (c == '"') quoted = false;
        parts.back() += c;
      }
      continue;
    }
    if (c == '"') quoted = true;
    else if (c == '[' || c == '{') ++depth;
    else if ((c == ']' || c == '}') && depth > 0) --depth;
    else if (c == ',' && depth == 0) {
      parts.emplace_back();
      continue;
    }
    parts.back() += c;
  }
  return parts;
}

}  // namespace

std::vector<config::Problem> check_sweep(const json& document, std::size_t max_points,
                                         const std::string& pointer_prefix) {
  return Checker(document, max_points, pointer_prefix).run(nullptr);
}

SweepPlan plan_sweep(const json& document, std::size_t max_points, const std::string& pointer_prefix) {
  SweepPlan plan;
  auto problems = Checker(document, max_points, pointer_prefix).run(&plan);
  if (!problems.empty()) throw config::ConfigError(std::move(problems));
  return plan;
}

void add_vary_option(json& document, const std::string& option) {
  const auto eq = option.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == option.size())
    throw config::ConfigError({{"", "--vary needs key.path=v1,v2,..., got '" + option + "'"}});
  const std::string key = option.substr(0, eq);
  if (!config::find_parameter(key)) throw config::ConfigError({{config_pointer(key), "--vary: unknown key"}});
  json values = json::array();
  for (const auto& text : split_top_level(option.substr(eq + 1))) {
    try {
      values.push_back(json::parse(text));
    } catch (const json::parse_error&) {
      values.push_back(text);
    }
  }
  if (!document.contains("vary") || !document["vary"].is_object()) document["vary"] = json::object();
  document["vary"][key] = values;
}

bool is_sweep_document(const json& document) {
  return document.is_object() &&
         (document.contains("base") || document.contains("points") || document.contains("vary"));
}

std::string value_text(const json& value) {
  if (value.is_string()) return value.get<std::string>();
  return value.dump();
}

}  // namespace sphdrop::sweep
