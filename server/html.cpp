#include "server/html.h"

namespace sphdrop::server::html {

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 16);
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string data_attribute(const std::string& name, const std::string& value) {
  return " data-" + name + "=\"" + escape(value) + "\"";
}

std::string document(const std::string& title, const std::string& page, const std::string& main,
                     const std::string& data_attributes) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
         "<title>" + escape(title) + " \xE2\x80\x93 sphdrop</title>"
         "<link rel=\"stylesheet\" href=\"/static/sphdrop.css\"></head>\n"
         "<body" + data_attribute("page", page) + data_attributes + ">\n"
         "<header><a class=\"brand\" href=\"/\">sphdrop</a><nav>"
         "<a href=\"/processes\">Processes</a><a href=\"/jobs\">Jobs</a>"
         "<a href=\"/openapi.json\">API</a></nav></header>\n<main>\n" +
         main + "\n</main>\n<script src=\"/static/sphdrop.js\"></script>\n</body></html>\n";
}

void send_page(httplib::Response& res, int status, const std::string& body) {
  res.status = status;
  res.set_header("Content-Security-Policy",
                 "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
                 "media-src 'self'; connect-src 'self'; form-action 'self'; base-uri 'none'; "
                 "frame-ancestors 'none'");
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "same-origin");
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "text/html; charset=utf-8");
}

}  // namespace sphdrop::server::html
