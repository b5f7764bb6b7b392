#include "server/pages.h"

#include "core/config/schema.h"
#include "server/html.h"

#include <cstdio>

namespace sphdrop::server::pages {

namespace {

using html::escape;

/// A document value as escaped text: strings as they are, numbers and booleans in JSON form.
std::string text(const json& v) {
  if (v.is_string()) return escape(v.get<std::string>());
  if (v.is_null()) return "";
  return escape(v.dump());
}

std::string text_at(const json& doc, const char* key) {
  return doc.is_object() && doc.contains(key) ? text(doc[key]) : "";
}

int progress_of(const json& status) {
  const json p = status.value("progress", json(0));
  return p.is_number() ? p.get<int>() : 0;
}

std::string badge(const json& status, const std::string& id = "") {
  const std::string s = status.value("status", std::string("unknown"));
  return "<span class=\"badge s-" + escape(s) + "\"" + (id.empty() ? "" : " id=\"" + id + "\"") + ">" +
         escape(s) + "</span>";
}

std::string progress_bar(int percent, const std::string& id = "") {
  const std::string p = std::to_string(percent);
  const std::string ident = id.empty() ? "" : " id=\"" + id + "\"";
  return "<progress" + ident + " max=\"100\" value=\"" + p + "\">" + p + "%</progress>";
}

std::string job_link(const std::string& id) {
  return "<a href=\"/jobs/" + escape(id) + "\"><code>" + escape(id) + "</code></a>";
}

std::string fact(const char* label, const std::string& id, const std::string& value) {
  return "<dt>" + escape(label) + "</dt><dd id=\"" + id + "\">" + value + "</dd>";
}

std::string tags_text(const json& tags) {
  std::string out;
  if (tags.is_object())
    for (auto it = tags.begin(); it != tags.end(); ++it)
      out += (out.empty() ? "" : ", ") + escape(it.key()) + " = " + text(*it);
  return out;
}

std::string number_text(const json& sim, const char* key, const char* format) {
  if (!sim.is_object() || !sim.contains(key) || !sim[key].is_number()) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, sim[key].get<double>());
  return buffer;
}

/// The facts of a job, each with an id the script updates.
std::string facts(const json& s) {
  const json sim = s.value("sim", json::object());
  std::string step = number_text(sim, "step", "%.0f");
  if (!step.empty()) step += " of " + number_text(sim, "total_steps", "%.0f");
  std::string time = number_text(sim, "time", "%.2f");
  if (!time.empty() && sim.contains("t_end")) time += " of " + number_text(sim, "t_end", "%.2f");
  std::string eta = s.contains("eta_seconds") ? text(s["eta_seconds"]) + " s (estimate)" : "";
  return "<dl class=\"facts\">" + fact("process", "f-process", text_at(s, "processID")) +
         fact("created", "f-created", text_at(s, "created")) +
         fact("started", "f-started", text_at(s, "started")) +
         fact("finished", "f-finished", text_at(s, "finished")) +
         fact("step", "f-step", escape(step)) + fact("simulated time", "f-time", escape(time)) +
         fact("particles", "f-particles", number_text(sim, "particles", "%.0f")) +
         fact("time left", "f-eta", eta) +
         fact("run time", "f-wall", number_text(s, "wall_seconds", "%.1f s")) +
         fact("tags", "f-tags", tags_text(s.value("tags", json::object()))) + "</dl>";
}

std::string head_of_job(const json& s, const std::string& id, const char* kind) {
  const bool final = s.value("status", "") == "successful" || s.value("status", "") == "failed" ||
                     s.value("status", "") == "dismissed";
  std::string failure;
  if (s.contains("failure") && s["failure"].is_object())
    failure = "<p class=\"failure\" id=\"failure\">failed (" + text_at(s["failure"], "kind") + "): " +
              text_at(s["failure"], "reason") + "</p>";
  return "<h1>" + escape(kind) + " <code>" + escape(id) + "</code></h1>\n"
         "<p class=\"state\">" + badge(s, "status") + " <span id=\"message\">" + text_at(s, "message") +
         "</span></p>\n" + failure +
         "<p class=\"bar\">" + progress_bar(progress_of(s), "progress") + " <span id=\"progress-text\">" +
         std::to_string(progress_of(s)) + "%</span></p>\n" + facts(s) + "\n"
         "<p class=\"actions\"><button type=\"button\" id=\"cancel\"" + (final ? " hidden" : "") +
         ">Cancel this job</button> <a href=\"/jobs/" + escape(id) + "/results\">results (JSON)</a> "
         "<a href=\"/jobs/" + escape(id) + "/outputs\">outputs (JSON)</a> "
         "<a href=\"/jobs/" + escape(id) + "/outputs.zip\">all outputs (outputs.zip)</a></p>\n";
}

std::string run_sections(const std::string& id) {
  const std::string e = escape(id);
  return "<div class=\"panels\">"
         "<section><h2>Latest frame</h2><img id=\"frame\" alt=\"the latest frame of job " + e + "\" hidden>"
         "<p class=\"note\" id=\"frame-note\">no frame yet</p></section>"
         "<section><h2>Movie</h2><video id=\"movie\" controls muted playsinline preload=\"auto\" hidden></video>"
         "<p class=\"note\" id=\"movie-note\">the movie is made when the run ends</p></section>"
         "<section><h2>Energy</h2><svg id=\"energy-plot\" class=\"plot\" viewBox=\"0 0 480 260\" role=\"img\" "
         "aria-label=\"kinetic and total energy against time\"></svg></section>"
         "<section><h2>Shape</h2><svg id=\"shape-plot\" class=\"plot\" viewBox=\"0 0 480 260\" role=\"img\" "
         "aria-label=\"aspect ratio and radius against time\"></svg></section></div>\n";
}

std::string sweep_sections(const json& s) {
  std::string rows;
  const json sweep = s.value("sweep", json::object());
  for (const auto& c : sweep.value("children", json::array())) {
    const std::string id = c.value("jobID", "");
    rows += "<tr data-job=\"" + escape(id) + "\"><td>" + text_at(c, "point") + "</td><td>" + job_link(id) +
            "</td><td>" + text_at(c, "label") + "</td><td class=\"st\">" + badge(c) + "</td><td>" +
            progress_bar(c.value("progress", 0)) + "</td></tr>";
  }
  const json counts = sweep.value("counts", json::object());
  std::string count_text;
  for (auto it = counts.begin(); it != counts.end(); ++it)
    count_text += (count_text.empty() ? "" : ", ") + escape(it.key()) + " " + text(*it);
  return "<section><h2>Points</h2><p id=\"counts\">" + count_text + "</p>"
         "<table id=\"children\"><thead><tr><th>point</th><th>job</th><th>values</th><th>status</th>"
         "<th>progress</th></tr></thead><tbody>" + rows + "</tbody></table></section>\n"
         "<section><h2>Sheet</h2><img id=\"sheet\" alt=\"every point's final drop\" hidden>"
         "<p class=\"note\" id=\"sheet-note\">the sheet is drawn when every point has ended</p>"
         "<p><a id=\"summary-link\" href=\"/jobs/" + text_at(s, "jobID") + "/outputs/summary.csv\">summary.csv</a></p>"
         "</section>\n";
}

std::string common_sections() {
  return "<section><h2>Outputs</h2><table id=\"outputs\"><thead><tr><th>file</th><th>kind</th>"
         "<th>bytes</th></tr></thead><tbody></tbody></table></section>\n"
         "<section><h2>Log</h2><pre id=\"log\">(loading)</pre></section>\n";
}

std::string inputs_table(const json& d) {
  std::string rows;
  if (d.value("id", "") == "sph-drop") {
    for (const auto& p : config::parameters())
      rows += "<tr><td><code>" + escape(p.path) + "</code></td><td><code>" + text(p.default_value) +
              "</code></td><td>" + escape(p.description) + "</td></tr>";
    return "<table class=\"inputs\"><thead><tr><th>key</th><th>default</th><th>meaning</th></tr></thead><tbody>" +
           rows + "</tbody></table>";
  }
  for (auto it = d.value("inputs", json::object()).begin(); it != d.value("inputs", json::object()).end(); ++it)
    rows += "<tr><td><code>" + escape(it.key()) + "</code></td><td>" + text_at(*it, "title") + "</td><td>" +
            text_at(*it, "description") + "</td></tr>";
  return "<table class=\"inputs\"><thead><tr><th>input</th><th>title</th><th>meaning</th></tr></thead><tbody>" +
         rows + "</tbody></table>";
}

std::string submit_form(const json& d) {
  const bool sweep = d.value("id", "") == "sph-drop-sweep";
  return std::string("<form id=\"submit-form\" class=\"submit\">"
         "<h2>Submit a job</h2>"
         "<p><label>Preset <select id=\"preset\" name=\"preset\"><option value=\"\">(defaults)</option></select></label></p>"
         "<p><label>Time steps <input id=\"steps\" name=\"steps\" type=\"number\" min=\"0\" step=\"1\" "
         "placeholder=\"as in the preset\"></label> "
         "<label>Frame every <input id=\"frame-every\" name=\"frame_every\" type=\"number\" min=\"0\" step=\"1\" "
         "placeholder=\"as in the preset\"></label></p>"
         "<p><label for=\"inputs\">") + (sweep ? "Sweep document" : "Run configuration") +
         " (JSON, the job's <code>inputs</code>)</label><br>"
         "<textarea id=\"inputs\" name=\"inputs\" rows=\"14\" cols=\"80\" spellcheck=\"false\">{}</textarea></p>"
         "<p><button type=\"submit\" id=\"submit\">Submit</button></p>"
         "<div id=\"submit-errors\" class=\"errors\" hidden><p id=\"submit-error\"></p><ul id=\"submit-problems\"></ul></div>"
         "</form>";
}

}  // namespace

std::string landing(const json& doc, const json& queue) {
  std::string links;
  for (const auto& l : doc.value("links", json::array()))
    links += "<li><a href=\"" + text_at(l, "href") + "\">" +
             (l.contains("title") ? text(l["title"]) : text_at(l, "rel")) + "</a></li>";
  const std::string main =
      "<h1>" + text_at(doc, "title") + "</h1><p>" + text_at(doc, "description") + "</p>"
      "<p class=\"queue\">" + text_at(queue, "running") + " running, " + text_at(queue, "accepted") +
      " waiting \xE2\x80\x94 <a href=\"/jobs\">all jobs</a>, <a href=\"/processes\">start one</a></p>"
      "<h2>Links</h2><ul>" + links + "</ul>";
  return html::document("Home", "landing", main);
}

std::string processes(const json& list) {
  std::string rows;
  for (const auto& p : list.value("processes", json::array())) {
    const std::string id = p.value("id", "");
    rows += "<tr><td><a href=\"/processes/" + escape(id) + "\">" + escape(id) + "</a></td><td>" +
            text_at(p, "title") + "</td><td>" + text_at(p, "description") + "</td></tr>";
  }
  return html::document("Processes", "processes",
                        "<h1>Processes</h1><table><thead><tr><th>id</th><th>title</th><th>what it does</th>"
                        "</tr></thead><tbody>" + rows + "</tbody></table>");
}

std::string process(const json& d) {
  const std::string id = d.value("id", "");
  const std::string main = "<h1>" + text_at(d, "title") + " <code>" + escape(id) + "</code></h1><p>" +
                           text_at(d, "description") + "</p>" + submit_form(d) +
                           "<h2>Inputs</h2>" + inputs_table(d);
  return html::document(d.value("title", id), "process", main, html::data_attribute("process", id));
}

std::string jobs(const json& list) {
  std::string rows;
  for (const auto& j : list.value("jobs", json::array())) {
    const std::string id = j.value("jobID", "");
    rows += "<tr data-job=\"" + escape(id) + "\"><td>" + job_link(id) + "</td><td>" + text_at(j, "processID") +
            "</td><td class=\"st\">" + badge(j) + "</td><td>" + progress_bar(progress_of(j)) +
            "</td><td class=\"msg\">" + text_at(j, "message") + "</td><td>" + text_at(j, "created") +
            "</td><td>" + tags_text(j.value("tags", json::object())) + "</td></tr>";
  }
  return html::document("Jobs", "jobs",
                        "<h1>Jobs</h1><p><a href=\"/processes\">Submit a job</a></p>"
                        "<table id=\"jobs\"><thead><tr><th>job</th><th>process</th><th>status</th>"
                        "<th>progress</th><th>message</th><th>created</th><th>tags</th></tr></thead><tbody>" +
                            rows + "</tbody></table>");
}

std::string job(const json& s) {
  const std::string id = s.value("jobID", "");
  const bool sweep = s.contains("sweep");
  const std::string main = head_of_job(s, id, sweep ? "Sweep" : "Job") +
                           (sweep ? sweep_sections(s) : run_sections(id)) + common_sections();
  return html::document((sweep ? "Sweep " : "Job ") + id, sweep ? "sweep" : "job", main,
                        html::data_attribute("job", id));
}

std::string not_found(const std::string& detail) {
  return html::document("Not found", "not-found", "<h1>Not found</h1><p>" + escape(detail) +
                                                      "</p><p><a href=\"/jobs\">All jobs</a></p>");
}

}  // namespace sphdrop::server::pages
