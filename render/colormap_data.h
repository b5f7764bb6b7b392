// The 256-entry RGB tables behind render/colormap.h (generated; see scripts/gen_colormaps.py).
#pragma once

namespace sphdrop::render::detail {

extern const float viridis_table[256][3];
extern const float magma_table[256][3];
extern const float inferno_table[256][3];
extern const float plasma_table[256][3];

}  // namespace sphdrop::render::detail
