// The particle fields of a run, declared once: name, label, unit, components and getter. The
// .vtp snapshots, the frames given to renderers, the schema's `output.frame.color_by` choices
// and the colour-bar labels all read this table.
//
// Units are the paper's reduced units: mass m (the particle mass scale), length L, time tau,
// and k_B = 1 (temperature in energy per mass units); d is the dimension.
#pragma once

#include "core/particles.h"

#include <cstddef>
#include <string>
#include <vector>

namespace sphdrop::io {

template <int D>
using FieldGetter = void (*)(const Particles<D>& p, std::size_t a, double* out);

struct ParticleField {
  std::string name;   // .vtp array and frame field name, color_by choice
  std::string label;  // for colour bars and plots
  std::string unit;
  int components = 1;        // 1, or 3 for vectors (z = 0 in 2-D)
  bool integer = false;      // whole numbers (ids), written as Int64
  bool in_snapshots = true;  // written to .vtp; else derived when a snapshot is read
  bool colour = true;        // a scalar that frames carry and color_by may choose
  /// For a field not in snapshots: the vector field whose length it is (speed = |velocity|).
  std::string length_of;
  FieldGetter<2> get2 = nullptr;
  FieldGetter<3> get3 = nullptr;

  template <int D>
  FieldGetter<D> getter() const {
    if constexpr (D == 2)
      return get2;
    else
      return get3;
  }
};

/// Every particle field, in snapshot order.
const std::vector<ParticleField>& particle_fields();

/// The field called `name`; nullptr if there is none.
const ParticleField* find_field(const std::string& name);

/// Names of the scalar fields frames carry (the color_by choices), the first the default.
std::vector<std::string> colour_field_names();

/// The field's values of every particle, `components` per particle, interleaved.
template <int D>
std::vector<double> field_values(const ParticleField& field, const Particles<D>& p);

}  // namespace sphdrop::io
