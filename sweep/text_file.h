// Writing a sweep's small text outputs (summary.csv, sweep.json) so that readers never see a
// half-written file: a temporary file beside it, then rename. (One helper for the CLI runner and
// the service's assembler; to be folded into the engine's atomic-write helper when it exists.)
#pragma once

#include <filesystem>
#include <string>

namespace sphdrop::sweep {

/// Throws std::runtime_error naming the file when it cannot be written.
void write_text_atomic(const std::filesystem::path& file, const std::string& text);

}  // namespace sphdrop::sweep
