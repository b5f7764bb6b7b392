#include "render/rerender.h"

#include "core/config/run_config.h"
#include "render/frame_writer.h"
#include "render/sheet.h"

#include <algorithm>
#include <cctype>
#include <set>

namespace sphdrop::render {

/// frame_<digits>.png
static bool is_frame_name(const std::string& name) {
  const size_t prefix = 6, suffix = 4;  // "frame_", ".png"
  if (name.size() <= prefix + suffix || name.rfind("frame_", 0) != 0 ||
      name.compare(name.size() - suffix, suffix, ".png") != 0)
    return false;
  return std::all_of(name.begin() + prefix, name.end() - suffix,
                     [](unsigned char c) { return std::isdigit(c) != 0; });
}

static size_t remove_stale_frames(const std::filesystem::path& dir, const std::set<std::string>& keep) {
  size_t removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && is_frame_name(name) && !keep.count(name)) {
      std::filesystem::remove(entry.path());
      ++removed;
    }
  }
  return removed;
}

RerenderResult rerender_frames(const RerenderRequest& request,
                               const std::function<void(size_t, size_t)>& progress) {
  const RunDirectory run = RunDirectory::open(request.run);
  const RunConfig config = frame_config(run, request.overrides);

  RerenderResult result;
  result.frames_dir = request.frames_dir.empty() ? request.run / "frames" : request.frames_dir;
  std::filesystem::create_directories(result.frames_dir);
  const auto own_state = frame_state_path(request.run / "frames");
  const auto state = frame_state_path(result.frames_dir);
  std::error_code ec;
  if (!request.refit && !std::filesystem::exists(state, ec) && std::filesystem::exists(own_state, ec))
    std::filesystem::copy_file(own_state, state);

  FrameWriter writer(config.output.frame, result.frames_dir,
                     request.refit ? FrameWriter::Reuse::Never : FrameWriter::Reuse::Always);
  writer.set_caption(kernel_caption(run.config()));
  std::set<std::string> written;
  const size_t total = run.snapshots().size();
  for (size_t i = 0; i < total; ++i) {
    written.insert(writer.write(run.load(i), static_cast<long>(i)).filename().string());
    result.frames = i + 1;
    if (progress) progress(i + 1, total);
  }
  result.removed = remove_stale_frames(result.frames_dir, written);
  return result;
}

}  // namespace sphdrop::render
