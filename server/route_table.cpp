#include "server/route_table.h"

#include <algorithm>
#include <regex>
#include <set>
#include <stdexcept>

namespace sphdrop::server {

namespace {

const std::set<std::string>& known_methods() {
  static const std::set<std::string> m = {"GET", "POST", "PUT", "PATCH", "DELETE"};
  return m;
}

/// Calls `literal(text)` and `param(name, pattern)` for the pieces of a path template.
template <class Literal, class Param>
void split_template(const std::string& path, Literal literal, Param param) {
  size_t i = 0;
  while (i < path.size()) {
    const size_t open = path.find('{', i);
    if (open == std::string::npos) {
      literal(path.substr(i));
      return;
    }
    literal(path.substr(i, open - i));
    const size_t close = path.find('}', open);
    if (close == std::string::npos) throw std::logic_error("route " + path + ": unclosed '{'");
    const std::string inside = path.substr(open + 1, close - open - 1);
    const size_t colon = inside.find(':');
    const std::string name = inside.substr(0, colon);
    if (name.empty()) throw std::logic_error("route " + path + ": empty parameter name");
    param(name, colon == std::string::npos ? std::string("[^/]+") : inside.substr(colon + 1));
    i = close + 1;
  }
}

std::string regex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::string("\\^$.|?*+()[]{}").find(c) != std::string::npos) out += '\\';
    out += c;
  }
  return out;
}

std::string lower_method(const std::string& m) {
  std::string out = m;
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return std::tolower(c); });
  return out;
}

}  // namespace

std::string RouteTable::document_path(const std::string& path) {
  std::string out;
  split_template(path, [&](const std::string& lit) { out += lit; },
                 [&](const std::string& name, const std::string&) { out += "{" + name + "}"; });
  return out;
}

std::string RouteTable::routing_pattern(const std::string& path) {
  std::string out;
  split_template(path, [&](const std::string& lit) { out += regex_escape(lit); },
                 [&](const std::string&, const std::string& pattern) { out += "(" + pattern + ")"; });
  return out;
}

Route Route::make(std::string method, std::string path, std::string operation_id,
                  std::string summary) {
  Route r;
  r.method = std::move(method);
  r.path = std::move(path);
  r.operation_id = std::move(operation_id);
  r.summary = std::move(summary);
  r.responses = json::object();
  return r;
}

void RouteTable::add(Route route) {
  if (installed_) throw std::logic_error("route " + route.path + ": the table is installed already");
  if (!known_methods().count(route.method))
    throw std::logic_error("route " + route.path + ": unknown method " + route.method);
  if (route.path.empty() || route.path[0] != '/')
    throw std::logic_error("route " + route.path + ": the path must start with '/'");
  if (!route.handler) throw std::logic_error("route " + route.path + ": no handler");
  if (!route.responses.is_object() || route.responses.empty())
    throw std::logic_error("route " + route.path + ": no documented response");
  const std::string pattern = routing_pattern(route.path);
  for (const auto& r : routes_) {
    if (r.method == route.method && routing_pattern(r.path) == pattern)
      throw std::logic_error("route " + route.method + " " + route.path + " is already in the table");
    if (r.operation_id == route.operation_id)
      throw std::logic_error("operationId " + route.operation_id + " is already in the table");
  }
  matchers_.emplace_back(pattern);  // throws std::regex_error when malformed
  routes_.push_back(std::move(route));
}

namespace {
thread_local const Route* t_current = nullptr;
}

const Route* RouteTable::current() { return t_current; }
void RouteTable::clear_current() { t_current = nullptr; }

bool wants_html(const httplib::Request& req) {
  if (req.has_param("f")) return req.get_param_value("f") == "html";
  const std::string accept = req.get_header_value("Accept");
  const auto html = accept.find("text/html");
  if (html == std::string::npos) return false;
  const auto json_at = std::min(accept.find("application/json"), accept.find("+json"));
  return html < json_at;
}

void RouteTable::attach_html(const std::string& operation_id, RouteHandler page) {
  for (auto& r : routes_)
    if (r.operation_id == operation_id) {
      if (r.method != "GET") throw std::logic_error("route " + operation_id + ": HTML pages are for GET");
      r.html = std::move(page);
      return;
    }
  throw std::logic_error("attach_html: no route " + operation_id);
}

void RouteTable::install(httplib::Server& server) const {
  installed_ = true;
  for (const auto& r : routes_) {
    const std::string pattern = routing_pattern(r.path);
    const Route* route = &r;
    auto call = [route](const httplib::Request& req, httplib::Response& res) {
      t_current = route;
      if (route->html && wants_html(req)) route->html(req, res);
      else route->handler(req, res);
    };
    if (r.method == "GET") server.Get(pattern, call);
    else if (r.method == "POST") server.Post(pattern, call);
    else if (r.method == "PUT") server.Put(pattern, call);
    else if (r.method == "PATCH") server.Patch(pattern, call);
    else if (r.method == "DELETE") server.Delete(pattern, call);
  }
}

const Route* RouteTable::find(const std::string& method, const std::string& path) const {
  for (size_t i = 0; i < routes_.size(); ++i)
    if (routes_[i].method == method && std::regex_match(path, matchers_[i])) return &routes_[i];
  return nullptr;
}

std::vector<std::string> RouteTable::methods_at(const std::string& path) const {
  std::set<std::string> methods;
  for (size_t i = 0; i < routes_.size(); ++i)
    if (std::regex_match(path, matchers_[i])) methods.insert(routes_[i].method);
  return {methods.begin(), methods.end()};
}

json RouteTable::openapi_paths() const {
  json paths = json::object();
  for (const auto& r : routes_) {
    json op = {{"summary", r.summary}, {"operationId", r.operation_id}};
    if (!r.parameters.empty()) op["parameters"] = r.parameters;
    if (!r.request_body.is_null()) op["requestBody"] = r.request_body;
    if (r.open) op["security"] = json::array();
    op["responses"] = r.responses;
    if (r.html && op["responses"].contains("200"))  // the page is the same resource's other form
      op["responses"]["200"]["content"]["text/html"] = {{"schema", {{"type", "string"}}}};
    paths[document_path(r.path)][lower_method(r.method)] = op;
  }
  return paths;
}

}  // namespace sphdrop::server
