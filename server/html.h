// HTML for the service's pages, built in plain C++: every piece of text that is not our own
// markup goes through escape() (element content and attribute values alike), and pages carry
// no inline script or style, so the Content-Security-Policy can forbid both (html_headers()).
#pragma once

#include <httplib.h>

#include <string>
#include <string_view>

namespace sphdrop::server::html {

/// & < > " ' as character references: safe in element content and quoted attribute values.
std::string escape(std::string_view text);

/// A complete document: head (title, /static/sphdrop.css), the site header with navigation,
/// `main` (our markup, its text already escaped), and /static/sphdrop.js. `page` and
/// `data_attributes` (pre-escaped name="value" pairs) go on <body> for the script.
std::string document(const std::string& title, const std::string& page, const std::string& main,
                     const std::string& data_attributes = "");

/// name="value" with the value escaped, for document()'s data attributes.
std::string data_attribute(const std::string& name, const std::string& value);

/// Sends an HTML page with the headers every page gets: Content-Security-Policy (scripts,
/// styles, images, media and fetches from this origin only; no inline code, no framing),
/// X-Content-Type-Options, Referrer-Policy, Cache-Control.
void send_page(httplib::Response& res, int status, const std::string& body);

}  // namespace sphdrop::server::html
