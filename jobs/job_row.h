// One job record from a row of the `jobs` columns in the order both stores select them (seq,
// id, process_id, status, message, request, config, tags, parent_id, particles, steps,
// created, updated, started, finished, progress, sim, eta_seconds, wall_seconds,
// failure_kind, failure_reason, cancel_requested, attempts, worker, lease_until, owner,
// sweep_id; times as milliseconds, JSON as text). `Row` reads column c: is_null(c), text(c),
// i64(c), real(c), flag(c).
#pragma once

#include "jobs/job.h"

namespace sphdrop::jobs {

inline json parse_json_column(const std::string& text) {
  if (text.empty()) return nullptr;
  return json::parse(text, nullptr, /*allow_exceptions=*/false);
}

template <class Row>
JobRecord read_job_row(const Row& s) {
  auto opt_text = [&](int c) { return s.is_null(c) ? std::optional<std::string>() : s.text(c); };
  auto opt_ms = [&](int c) { return s.is_null(c) ? std::optional<Millis>() : Millis(s.i64(c)); };
  JobRecord r;
  r.seq = s.i64(0);
  r.id = s.text(1);
  r.process_id = s.text(2);
  r.status = parse_status(s.text(3)).value_or(JobStatus::Failed);
  r.message = s.text(4);
  r.request = parse_json_column(s.text(5));
  r.config = parse_json_column(s.text(6));
  r.tags = parse_json_column(s.text(7));
  if (!r.tags.is_object()) r.tags = json::object();
  r.parent_id = opt_text(8);
  r.particles = static_cast<long>(s.i64(9));
  r.steps = static_cast<long>(s.i64(10));
  r.created = s.i64(11);
  r.updated = s.i64(12);
  r.started = opt_ms(13);
  r.finished = opt_ms(14);
  r.progress = static_cast<int>(s.i64(15));
  if (!s.is_null(16)) r.sim = parse_json_column(s.text(16));
  if (!s.is_null(17)) r.eta_seconds = s.real(17);
  r.wall_seconds = s.real(18);
  r.failure_kind = opt_text(19);
  r.failure_reason = opt_text(20);
  r.cancel_requested = s.flag(21);
  r.attempts = static_cast<int>(s.i64(22));
  r.worker = opt_text(23);
  r.lease_until = opt_ms(24);
  r.owner = s.text(25);
  r.sweep_id = opt_text(26);
  return r;
}

}  // namespace sphdrop::jobs
