#include "server/input_schema.h"

#include "core/config/schema.h"

namespace sphdrop::server {

namespace {

/// JSON Schema's numeric exclusiveMinimum becomes minimum + exclusiveMinimum: true (the tighter
/// of the two bounds when both were given); likewise for the maximum (`upper`).
void convert_exclusive_bound(json& s, const char* exclusive, const char* inclusive, bool upper) {
  auto it = s.find(exclusive);
  if (it == s.end() || !it->is_number()) return;
  const double e = it->get<double>();
  const auto in = s.find(inclusive);
  const bool exclusive_is_tighter =
      in == s.end() || !in->is_number() || (upper ? e <= in->get<double>() : e >= in->get<double>());
  if (exclusive_is_tighter) {
    s[inclusive] = *it;
    *it = true;
  } else {
    s.erase(exclusive);
  }
}

void convert_type(json& s) {
  auto it = s.find("type");
  if (it == s.end() || !it->is_array()) return;
  json types = json::array();
  bool nullable = false;
  for (const auto& t : *it) {
    if (t == "null") nullable = true;
    else types.push_back(t);
  }
  if (nullable) s["nullable"] = true;
  if (types.size() == 1) {
    *it = types[0];
    return;
  }
  // several types: one alternative per type, the other keywords stay on the outer schema
  s.erase("type");
  json any = json::array();
  for (const auto& t : types) any.push_back({{"type", t}});
  s["anyOf"] = any;
}

}  // namespace

json to_openapi30(const json& in) {
  if (!in.is_object()) return in;
  json s = json::object();
  for (auto it = in.begin(); it != in.end(); ++it) {
    const std::string& k = it.key();
    if (k == "$schema" || k == "$id" || k == "$comment") continue;
    if (k == "properties" && it->is_object()) {
      json props = json::object();
      for (auto p = it->begin(); p != it->end(); ++p) props[p.key()] = to_openapi30(*p);
      s[k] = props;
    } else if ((k == "items" || k == "additionalProperties" || k == "not") && it->is_object()) {
      s[k] = to_openapi30(*it);
    } else if ((k == "anyOf" || k == "oneOf" || k == "allOf") && it->is_array()) {
      json list = json::array();
      for (const auto& sub : *it) list.push_back(to_openapi30(sub));
      s[k] = list;
    } else if (k == "const") {
      s["enum"] = json::array({*it});
    } else if (k == "examples" && it->is_array()) {
      if (!it->empty()) s["example"] = (*it)[0];
    } else {
      s[k] = *it;
    }
  }
  convert_type(s);
  convert_exclusive_bound(s, "exclusiveMinimum", "minimum", false);
  convert_exclusive_bound(s, "exclusiveMaximum", "maximum", true);
  if (s.value("nullable", false) && s.contains("enum") && s["enum"].is_array()) {
    bool has_null = false;
    for (const auto& v : s["enum"]) has_null = has_null || v.is_null();
    if (!has_null) s["enum"].push_back(nullptr);  // OpenAPI 3.0.3: nullable enums list null
  }
  return s;
}

json service_input_schema() {
  json s = config::json_schema();
  s["properties"]["initial"]["properties"].erase("from_checkpoint");
  return s;
}

json service_input_schema_oas30() { return to_openapi30(service_input_schema()); }

}  // namespace sphdrop::server
