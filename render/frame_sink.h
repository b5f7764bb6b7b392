// Placeholder until the render module lands (issue 4): no frames.
#pragma once
#include "core/run/run_driver.h"
#include <memory>
namespace sphdrop::render {
inline std::unique_ptr<FrameSink> make_frame_sink(const RunConfig&) { return nullptr; }
}  // namespace sphdrop::render
