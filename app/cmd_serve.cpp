// Placeholder until the service lands (issue 5): the command fails loudly.
#include "app/commands.h"

#include <cstdio>

namespace sphdrop::cli {
int cmd_serve(int, char**) {
  std::fprintf(stderr, "sphdrop serve: not available in this build yet\n");
  return 2;
}
}  // namespace sphdrop::cli
