#include "core/run/openmp_waiting.h"

#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace sphdrop {

void choose_openmp_waiting(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  // Under valgrind /proc/self/exe is the valgrind tool, not this program: keep the default.
  if (const char* preload = std::getenv("LD_PRELOAD"); preload && std::strstr(preload, "vgpreload"))
    return;
  if (::setenv("GOMP_SPINCOUNT", kSpinCount, 1) != 0) return;
  ::execv("/proc/self/exe", argv);
  // still here: the program keeps libgomp's default waiting (the variable stays set, so a
  // child process started later gets the short spin)
}

}  // namespace sphdrop
