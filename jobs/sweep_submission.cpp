// JobService::submit_sweep: a sph-drop-sweep job and one ordinary sph-drop child job per point,
// each child checked exactly as a submission of its own (schema, limits, from_job), stored in
// one transaction (JobStore::submit_sweep).
#include "jobs/job_service.h"

#include "jobs/log.h"
#include "jobs/sweep_assembler.h"
#include "sweep/sweep_spec.h"

#include <algorithm>
#include <map>

namespace sphdrop::jobs {

namespace {

/// "/kernel/adke/k" for "kernel.adke.k".
std::string key_pointer(const std::string& key) {
  std::string p = "/" + key;
  std::replace(p.begin(), p.end(), '.', '/');
  return p;
}

/// Where a point's own problem belongs in the sweep document: the origin of the varied value
/// it concerns, or the base configuration.
std::string sweep_pointer(const sweep::SweepPoint& point, const std::string& child_pointer) {
  const std::string inputs = "/inputs";
  if (child_pointer.rfind(inputs, 0) != 0) return child_pointer;  // /tags, the envelope
  const std::string rel = child_pointer.substr(inputs.size());
  for (auto it = point.origins.begin(); it != point.origins.end(); ++it) {
    const std::string own = key_pointer(it.key());
    if (rel.compare(0, own.size(), own) == 0) return it->get<std::string>();
  }
  return inputs + "/base" + rel;
}

/// Problems of the points, once each: a problem every point has is reported plainly, one that
/// only some points have names them.
std::vector<config::Problem> merge_point_problems(
    const std::vector<std::pair<const sweep::SweepPoint*, config::Problem>>& found, std::size_t points) {
  std::map<std::pair<std::string, std::string>, std::vector<const sweep::SweepPoint*>> groups;
  std::vector<std::pair<std::string, std::string>> order;
  for (const auto& [point, problem] : found) {
    const auto key = std::make_pair(sweep_pointer(*point, problem.pointer), problem.detail);
    auto& members = groups[key];
    if (members.empty()) order.push_back(key);
    if (std::find(members.begin(), members.end(), point) == members.end()) members.push_back(point);
  }
  std::vector<config::Problem> out;
  for (const auto& key : order) {
    const auto& members = groups[key];
    const bool everywhere = members.size() == points || key.first.rfind("/inputs/base", 0) != 0;
    if (everywhere) {
      out.push_back({key.first, key.second});
      continue;
    }
    for (const auto* p : members) out.push_back({key.first, "point " + p->name + " (" + p->label + "): " + key.second});
  }
  return out;
}

json plan_record(const sweep::SweepPlan& plan, const std::vector<NewJob>& children) {
  json points = json::array();
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    const auto& p = plan.points[i];
    points.push_back({{"name", p.name}, {"label", p.label}, {"values", p.values}, {"job", children[i].id}});
  }
  return {{"keys", plan.keys}, {"points", points}, {"base", plan.base}};
}

}  // namespace

SubmitResponse JobService::submit_sweep(const SubmitRequest& req) {
  SubmitResponse out;
  out.problems = req.envelope_problems;
  const auto structure = sweep::check_sweep(req.inputs, static_cast<std::size_t>(limits_.max_sweep_points), "/inputs");
  out.problems.insert(out.problems.end(), structure.begin(), structure.end());
  if (!structure.empty()) return out;
  const sweep::SweepPlan plan =
      sweep::plan_sweep(req.inputs, static_cast<std::size_t>(limits_.max_sweep_points), "/inputs");

  std::vector<NewJob> children;
  std::vector<std::pair<const sweep::SweepPoint*, config::Problem>> found;
  for (const auto& point : plan.points) {
    SubmitRequest child;
    child.inputs = point.config;
    child.tags = req.tags;
    child.principal = req.principal;
    child.admin = req.admin;
    child.prepare_only = true;
    SubmitResponse r = submit(child);
    if (r.kind == SubmitResponse::Kind::Prepared) children.push_back(std::move(*r.prepared));
    for (auto& p : r.problems) found.emplace_back(&point, std::move(p));
  }
  const auto point_problems = merge_point_problems(found, plan.points.size());
  out.problems.insert(out.problems.end(), point_problems.begin(), point_problems.end());
  if (!out.problems.empty() || children.size() != plan.points.size()) return out;

  NewJob parent;
  parent.id = new_job_id();
  parent.process_id = kSweepProcessId;
  parent.tags = children.front().tags;  // checked with the first point
  parent.request = {{"inputs", req.inputs}, {"tags", parent.tags}};
  if (req.extra.is_object()) parent.request.update(req.extra);
  parent.config = plan_record(plan, children);
  parent.owner = req.principal;
  for (auto& c : children) {
    parent.particles += c.particles;
    parent.steps += c.steps;
    c.sweep_id = parent.id;
  }
  if (req.idempotency_key)
    parent.idempotency = NewJob::Key{req.principal, *req.idempotency_key, request_hash(parent.request)};

  SubmitLimits limits;
  limits.max_queued = limits_.max_queued;
  limits.owner_max_queued = limits_.owner_max_queued;
  limits.owner_max_active = limits_.owner_max_active;
  const SubmitResult r = store_.submit_sweep(parent, children, limits);
  settle(r, req.principal,
         parent.id + " accepted sweep points=" + std::to_string(children.size()) +
             " particles=" + std::to_string(parent.particles) + " steps=" + std::to_string(parent.steps),
         out);
  return out;
}

std::vector<JobRecord> JobService::sweep_children(const JobRecord& sweep) {
  return jobs::sweep_children(store_, sweep, static_cast<int>(std::max<long>(limits_.max_sweep_points, 1)) + 1);
}

}  // namespace sphdrop::jobs
