#include "app/self_analyze.h"

#include "render/child_process.h"

namespace sphdrop::cli {

std::string analyze_with_self(const std::filesystem::path& dir) {
  render::ChildRequest r;
  r.argv = {"/proc/self/exe", "analyze", dir.string(), "--quiet"};
  r.stderr_file = dir / ".analyze-errors";
  r.timeout_seconds = 600;
  const auto result = render::run_child(r);
  const std::string said = render::tail_of_file(r.stderr_file, 2);
  std::error_code ec;
  std::filesystem::remove(r.stderr_file, ec);
  if (result.succeeded()) return "";
  return "sphdrop analyze " + result.describe(r.timeout_seconds) + (said.empty() ? "" : ": " + said);
}

}  // namespace sphdrop::cli
