#include "app/commands.h"
#include <cstdio>
namespace sphdrop::cli {
int cmd_analyze(int, char**) {
  std::fprintf(stderr, "sphdrop analyze: not available in this build yet\n");
  return 2;
}
}  // namespace sphdrop::cli
