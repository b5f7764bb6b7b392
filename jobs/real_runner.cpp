// The production runner, in its own translation unit so that tests which inject a runner do not
// need the simulation driver.
#include "jobs/worker_pool.h"

namespace sphdrop::jobs {

Runner default_runner() {
  return [](const RunConfig& config, const std::filesystem::path& out_dir, const RunHooks& hooks) {
    return run_simulation(config, out_dir, hooks);
  };
}

}  // namespace sphdrop::jobs
