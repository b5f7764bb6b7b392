#include "render/run_directory.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sphdrop::render {

RunDirectory RunDirectory::open(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::runtime_error(dir.string() + ": not a run folder (no such directory)");
  RunDirectory run;
  run.dir_ = dir;
  const auto run_json = dir / "run.json";
  if (!std::filesystem::exists(run_json, ec))
    throw std::runtime_error(dir.string() + ": not a run folder (no run.json)");
  const config::json doc = config::read_json_file(run_json.string());
  if (!doc.is_object() || !doc.contains("config") || !doc["config"].is_object())
    throw std::runtime_error(run_json.string() + ": has no \"config\" object");
  run.config_ = doc["config"];
  const auto pvd = dir / "particles.pvd";
  if (!std::filesystem::exists(pvd, ec))
    throw std::runtime_error(dir.string() + ": no particle snapshots (particles.pvd missing)");
  run.snapshots_ = io::read_pvd(pvd);
  if (run.snapshots_.empty()) throw std::runtime_error(pvd.string() + ": lists no snapshot");
  std::stable_sort(run.snapshots_.begin(), run.snapshots_.end(),
                   [](const io::PvdEntry& a, const io::PvdEntry& b) { return a.time < b.time; });
  return run;
}

size_t RunDirectory::nearest(double time) const {
  size_t best = 0;
  for (size_t i = 1; i < snapshots_.size(); ++i)
    if (std::fabs(snapshots_[i].time - time) < std::fabs(snapshots_[best].time - time)) best = i;
  return best;
}

FrameData RunDirectory::load(size_t index) const {
  if (index >= snapshots_.size())
    throw std::out_of_range(dir_.string() + ": no snapshot " + std::to_string(index));
  return io::to_frame(io::read_vtp(dir_ / snapshots_[index].file));
}

RunConfig frame_config(const RunDirectory& run, const std::vector<std::string>& overrides) {
  config::json doc = run.config();
  for (const auto& assignment : overrides) {
    const std::string key = assignment.substr(0, assignment.find('='));
    if (key.rfind("output.frame.", 0) != 0) {
      std::string pointer = "/" + key;
      std::replace(pointer.begin(), pointer.end(), '.', '/');
      throw config::ConfigError({{pointer, "--set: only output.frame.* keys change a rendering "
                                             "(the simulation is not rerun)"}});
    }
    config::apply_override(doc, assignment);
  }
  return RunConfig::from_json(doc);
}

}  // namespace sphdrop::render
