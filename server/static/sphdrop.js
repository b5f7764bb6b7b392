// The service's pages, kept current by polling the JSON resources (no framework). Text from the
// service is only ever put into the page as text (textContent) and URLs only when they point
// into this origin, so nothing a client submitted can run here.
"use strict";
(function () {
  const body = document.body;
  const $ = (id) => document.getElementById(id);
  const FINAL = ["successful", "failed", "dismissed"];

  function getJSON(path) {
    return fetch(path, { headers: { Accept: "application/json" }, cache: "no-store" }).then((r) => {
      if (!r.ok) throw new Error(path + ": HTTP " + r.status);
      return r.json();
    });
  }
  function getText(path) {
    return fetch(path, { cache: "no-store" }).then((r) => (r.ok ? r.text() : null));
  }
  function setText(id, value) {
    const el = $(id);
    if (el) el.textContent = value === undefined || value === null ? "" : String(value);
  }
  function encodeName(name) {
    return name.split("/").map(encodeURIComponent).join("/");
  }
  function jobPath(id, tail) {
    return "/jobs/" + encodeURIComponent(id) + (tail || "");
  }
  function element(tag, text, attrs) {
    const el = document.createElement(tag);
    if (text !== undefined && text !== null) el.textContent = String(text);
    for (const [k, v] of Object.entries(attrs || {})) el.setAttribute(k, v);
    return el;
  }
  function badge(status) {
    return element("span", status, { class: "badge s-" + String(status).replace(/[^a-z]/g, "") });
  }
  function bar(percent) {
    const p = element("progress", percent + "%", { max: "100" });
    p.value = Number(percent) || 0;
    return p;
  }
  function link(href, text) {
    return element("a", text, { href: href });
  }
  function fixed(v, digits) {
    return typeof v === "number" ? v.toFixed(digits) : "";
  }

  // --- plots: polylines in an SVG, from energy.csv -----------------------------------------
  function parseCSV(text) {
    const lines = text.trim().split("\n");
    const names = lines[0].split(",");
    const columns = {};
    names.forEach((n) => (columns[n] = []));
    for (let i = 1; i < lines.length; i++) {
      const cells = lines[i].split(",");
      if (cells.length !== names.length) continue; // a line being written
      names.forEach((n, k) => columns[n].push(Number(cells[k])));
    }
    return columns;
  }
  const SVG = "http://www.w3.org/2000/svg";
  function svgElement(tag, attrs, text) {
    const el = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
    if (text !== undefined) el.textContent = text;
    return el;
  }
  // series: [{label, x: [...], y: [...], color, log}] drawn on one time axis, each on its own
  // vertical scale (its range printed in the legend).
  function plot(svg, series) {
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    const W = 480, H = 260, L = 40, R = 10, T = 10, B = 40;
    svg.appendChild(svgElement("rect", { x: L, y: T, width: W - L - R, height: H - T - B, class: "frame" }));
    const xs = series.length ? series[0].x : [];
    if (xs.length < 2) {
      svg.appendChild(svgElement("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }, "no data yet"));
      return;
    }
    const x0 = xs[0], x1 = xs[xs.length - 1] || 1;
    const sx = (x) => L + ((x - x0) / (x1 - x0 || 1)) * (W - L - R);
    const number = (v) => (Math.abs(v) >= 1e-3 && Math.abs(v) < 1e5) || v === 0 ? v.toPrecision(4) : v.toExponential(2);
    series.forEach((s, k) => {
      // log scale: the range of the positive values; zeros (a drop at rest) sit at the bottom
      const finite = s.y.filter((v) => Number.isFinite(v) && (!s.log || v > 0));
      if (!finite.length) return;
      const scaled = (v) => (s.log ? Math.log10(v) : v);
      let lo = Math.min(...finite.map(scaled)), hi = Math.max(...finite.map(scaled));
      const ys = s.y.map((v) => (s.log && !(v > 0) ? lo : scaled(v)));
      if (hi - lo < 1e-12 * Math.max(1, Math.abs(hi))) { lo -= 0.5; hi += 0.5; }
      const sy = (y) => T + (1 - (y - lo) / (hi - lo)) * (H - T - B);
      const points = ys.map((y, i) => sx(s.x[i]).toFixed(1) + "," + sy(y).toFixed(1)).join(" ");
      svg.appendChild(svgElement("polyline", { points: points, fill: "none", stroke: s.color, "stroke-width": "1.5" }));
      const range = s.log ? "10^" + lo.toFixed(1) + " \u2013 10^" + hi.toFixed(1) : number(lo) + " \u2013 " + number(hi);
      svg.appendChild(svgElement("text", { x: L + 6, y: T + 14 + 14 * k, fill: s.color }, s.label + " (" + range + ")"));
    });
    svg.appendChild(svgElement("text", { x: L, y: H - 22 }, "t = " + x0.toPrecision(3)));
    svg.appendChild(svgElement("text", { x: W - R, y: H - 22, "text-anchor": "end" }, "t = " + x1.toPrecision(4)));
    svg.appendChild(svgElement("text", { x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle" }, "time"));
  }
  function drawPlots(csv) {
    const c = parseCSV(csv);
    if (!c.time) return;
    if ($("energy-plot"))
      plot($("energy-plot"), [
        { label: "kinetic energy, log", x: c.time, y: c.e_kinetic || [], color: "#c0392b", log: true },
        { label: "total energy drift (E \u2212 E0)/|E0|", x: c.time, color: "#2c3e50",
          y: (c.e_total || []).map((e, i, all) => (e - all[0]) / (Math.abs(all[0]) || 1)) },
      ]);
    if ($("shape-plot"))
      plot($("shape-plot"), [
        { label: "aspect ratio a/b", x: c.time, y: c.aspect_ratio || [], color: "#2471a3" },
        { label: "radius R", x: c.time, y: c.radius || [], color: "#7d3c98" },
      ]);
  }

  // --- a job's page -------------------------------------------------------------------------
  function showStatus(s) {
    const st = $("status");
    if (st) {
      st.textContent = s.status;
      st.className = "badge s-" + String(s.status).replace(/[^a-z]/g, "");
    }
    setText("message", s.message);
    const p = $("progress");
    if (p) p.value = Number(s.progress) || 0;
    setText("progress-text", (Number(s.progress) || 0) + "%");
    const sim = s.sim || {};
    setText("f-started", s.started);
    setText("f-finished", s.finished);
    if (typeof sim.step === "number") setText("f-step", sim.step + " of " + sim.total_steps);
    if (typeof sim.time === "number") setText("f-time", fixed(sim.time, 2) + (typeof sim.t_end === "number" ? " of " + fixed(sim.t_end, 2) : ""));
    setText("f-eta", typeof s.eta_seconds === "number" ? s.eta_seconds + " s (estimate)" : "");
    setText("f-wall", typeof s.wall_seconds === "number" ? fixed(s.wall_seconds, 1) + " s" : "");
    const cancel = $("cancel");
    if (cancel) cancel.hidden = FINAL.includes(s.status);
    if (s.failure) {
      let f = $("failure");
      if (!f) {
        f = element("p", "", { id: "failure", class: "failure" });
        $("progress").parentNode.before(f);
      }
      f.textContent = "failed (" + s.failure.kind + "): " + s.failure.reason;
    }
  }
  function showOutputs(id, listing) {
    const tbody = $("outputs") && $("outputs").querySelector("tbody");
    const names = new Set();
    let lastFrame = null;
    if (tbody) tbody.replaceChildren();
    for (const o of listing.outputs || []) {
      names.add(o.name);
      if (o.kind === "frame") lastFrame = o.name;
      if (tbody) {
        const tr = element("tr");
        const td = element("td");
        td.appendChild(link(jobPath(id, "/outputs/" + encodeName(o.name)), o.name));
        tr.append(td, element("td", o.kind), element("td", o.bytes, { class: "num" }));
        tbody.appendChild(tr);
      }
    }
    const frame = $("frame");
    if (frame && lastFrame) {
      const src = jobPath(id, "/outputs/" + encodeName(lastFrame));
      if (frame.dataset.name !== lastFrame) {
        frame.dataset.name = lastFrame;
        frame.src = src;
        frame.hidden = false;
        setText("frame-note", lastFrame);
      }
    }
    const movie = $("movie");
    if (movie && names.has("movie.mp4") && !movie.getAttribute("src")) {
      movie.src = jobPath(id, "/outputs/movie.mp4");
      movie.hidden = false;
      movie.load();
      setText("movie-note", "movie.mp4");
    }
    const sheet = $("sheet");
    if (sheet && names.has("sheet.png") && !sheet.getAttribute("src")) {
      sheet.src = jobPath(id, "/outputs/sheet.png");
      sheet.hidden = false;
      setText("sheet-note", "");
    }
    return names;
  }
  function showChildren(s) {
    const tbody = $("children") && $("children").querySelector("tbody");
    if (!tbody || !s.sweep) return;
    tbody.replaceChildren();
    for (const c of s.sweep.children || []) {
      const tr = element("tr", null, { "data-job": c.jobID });
      const job = element("td");
      job.appendChild(link(jobPath(c.jobID), c.jobID));
      const st = element("td", null, { class: "st" });
      st.appendChild(badge(c.status));
      const pr = element("td");
      pr.appendChild(bar(c.progress || 0));
      tr.append(element("td", c.point), job, element("td", c.label), st, pr);
      tbody.appendChild(tr);
    }
    const counts = s.sweep.counts || {};
    setText("counts", Object.keys(counts).map((k) => k + " " + counts[k]).join(", "));
  }
  function jobPage(id) {
    let polls = 0;
    const cancel = $("cancel");
    if (cancel)
      cancel.addEventListener("click", () => {
        cancel.disabled = true;
        fetch(jobPath(id), { method: "DELETE", headers: { Accept: "application/json" } })
          .then((r) => r.json())
          .then(showStatus)
          .finally(() => (cancel.disabled = false));
      });
    function refreshFiles(final) {
      getJSON(jobPath(id, "/outputs")).then((listing) => {
        const names = showOutputs(id, listing);
        if (final && !names.has("movie.mp4")) setText("movie-note", "no movie: the job ended without one (see its log)");
        if (names.has("energy.csv") && (final || polls % 3 === 1)) getText(jobPath(id, "/outputs/energy.csv")).then((t) => t && drawPlots(t));
      }).catch(() => {});
      getText(jobPath(id, "/log")).then((t) => setText("log", t === null ? "(no log for this job)" : t));
    }
    function poll() {
      polls++;
      getJSON(jobPath(id))
        .then((s) => {
          showStatus(s);
          showChildren(s);
          const final = FINAL.includes(s.status);
          refreshFiles(final);
          if (!final) setTimeout(poll, 1000);
        })
        .catch(() => setTimeout(poll, 3000));
    }
    poll();
  }

  // --- the job list -------------------------------------------------------------------------
  function jobsPage() {
    const tbody = $("jobs").querySelector("tbody");
    function poll() {
      getJSON("/jobs?limit=100")
        .then((list) => {
          tbody.replaceChildren();
          for (const j of list.jobs || []) {
            const tr = element("tr", null, { "data-job": j.jobID });
            const job = element("td");
            job.appendChild(link(jobPath(j.jobID), j.jobID));
            const st = element("td", null, { class: "st" });
            st.appendChild(badge(j.status));
            const pr = element("td");
            pr.appendChild(bar(j.progress || 0));
            const tags = Object.entries(j.tags || {}).map(([k, v]) => k + " = " + v).join(", ");
            tr.append(job, element("td", j.processID), st, pr, element("td", j.message, { class: "msg" }), element("td", j.created), element("td", tags));
            tbody.appendChild(tr);
          }
        })
        .catch(() => {})
        .finally(() => setTimeout(poll, 2000));
    }
    setTimeout(poll, 2000);
  }

  // --- the submission form of a process -----------------------------------------------------
  function processPage(process) {
    const select = $("preset"), inputs = $("inputs"), form = $("submit-form");
    const sweep = process === "sph-drop-sweep";
    let presets = [];
    getJSON("/presets").then((doc) => {
      presets = (doc.presets || []).filter((p) => p.kind === (sweep ? "sweep" : "run"));
      for (const p of presets) select.appendChild(element("option", p.name, { value: p.name }));
    });
    select.addEventListener("change", () => {
      const p = presets.find((x) => x.name === select.value);
      inputs.value = JSON.stringify(p ? p.inputs : {}, null, 2);
    });
    function showProblem(title, problems) {
      $("submit-errors").hidden = false;
      setText("submit-error", title);
      const ul = $("submit-problems");
      ul.replaceChildren();
      for (const e of problems || []) ul.appendChild(element("li", (e.pointer || e.parameter || "/") + ": " + e.detail));
    }
    form.addEventListener("submit", (event) => {
      event.preventDefault();
      let doc;
      try {
        doc = JSON.parse(inputs.value || "{}");
      } catch (e) {
        return showProblem("the inputs are not valid JSON: " + e.message);
      }
      const run = sweep ? (doc.base = doc.base || {}) : doc;
      const steps = $("steps").value, every = $("frame-every").value;
      if (steps !== "") (run.time = run.time || {}).steps = Number(steps);
      if (every !== "") (run.output = run.output || {}).frame_every = Number(every);
      $("submit").disabled = true;
      fetch("/processes/" + encodeURIComponent(process) + "/execution", {
        method: "POST",
        headers: { "Content-Type": "application/json", Accept: "application/json", Prefer: "respond-async" },
        body: JSON.stringify({ inputs: doc }),
      })
        .then((r) => r.json().then((b) => ({ ok: r.ok, body: b })))
        .then(({ ok, body }) => {
          if (ok && body.jobID) window.location.assign(jobPath(body.jobID));
          else showProblem(body.detail || body.title || "the service refused the job", body.errors);
        })
        .catch((e) => showProblem(String(e)))
        .finally(() => ($("submit").disabled = false));
    });
  }

  const page = body.dataset.page;
  if (page === "job" || page === "sweep") jobPage(body.dataset.job);
  else if (page === "jobs") jobsPage();
  else if (page === "process") processPage(body.dataset.process);
})();
