// The final state of a 2-D run, from its checkpoint re-evaluated with the run's model: radial
// number-density profile and its 90 % -> 10 % width, ring count, core pressure from the pair
// virial and from the EOS (p + p_co) and the Laplace surface tension R P, particle pairing, the
// outer ring's smoothing lengths against the bulk's (V5), the bulk density against the van der
// Waals coexistence density at the core temperature, the spread of T and its texture by region
// (core, sub-surface, surface layer: V11), the surface layers by density deficit (V14) and a/b
// from the particle extents (docs/validation.md).
#pragma once

#include "core/config/run_config.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace sphdrop::analysis {

/// `bin` is the radial bin width of the profiles. Throws std::runtime_error for an unreadable
/// checkpoint.
nlohmann::json final_state(const RunConfig& cfg, const std::filesystem::path& checkpoint,
                           double bin);

}  // namespace sphdrop::analysis
