#include "app/commands.h"
#include <cstdio>
namespace sphdrop::cli {
int cmd_run(int, char**) { std::fprintf(stderr, "not yet\n"); return 2; }
int cmd_schema(int, char**) { return 2; }
int cmd_analyze(int, char**) { return 2; }
}
