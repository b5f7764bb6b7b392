// The HTML pages of the service, each made from the same JSON document its resource serves
// (so the page and the API never disagree): the landing page, the process list, a process
// with a submission form, the job list with progress bars, a job (live progress, latest frame,
// energy and shape plots, movie, outputs, log, cancel) and a sweep (its children and sheet).
// The server renders the state at request time; /static/sphdrop.js keeps it current by polling
// the JSON resources. Every value from a document is escaped (server/html.h).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace sphdrop::server::pages {

using nlohmann::json;

/// `landing`: the landing-page document; `queue`: {"accepted": n, "running": n}.
std::string landing(const json& landing, const json& queue);
/// `list`: the /processes document.
std::string processes(const json& list);
/// `description`: a process description; the form submits to its execution endpoint.
std::string process(const json& description);
/// `list`: the /jobs document.
std::string jobs(const json& list);
/// `status`: a job's statusInfo (a sweep's with its "sweep" member).
std::string job(const json& status);
/// A page saying what was not found (the problem's detail).
std::string not_found(const std::string& detail);

}  // namespace sphdrop::server::pages
