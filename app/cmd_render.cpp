// Placeholder until the render module lands (issue 4): these commands fail loudly.
#include "app/commands.h"

#include <cstdio>

namespace sphdrop::cli {
static int not_built(const char* what) {
  std::fprintf(stderr, "sphdrop %s: not available in this build yet\n", what);
  return 2;
}
int cmd_sheet(int, char**) { return not_built("sheet"); }
int cmd_plot(int, char**) { return not_built("plot"); }
int cmd_render(int, char**) { return not_built("render"); }
}  // namespace sphdrop::cli
