// The energy.csv reader is core's (core/io/energy_table.h); render keeps its name for it.
#pragma once

#include "core/io/energy_table.h"

namespace sphdrop::render {

using io::EnergyTable;

}  // namespace sphdrop::render
