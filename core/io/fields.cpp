#include "core/io/fields.h"

namespace sphdrop::io {

namespace {

// A captureless generic lambda converts to the getter of either dimension: each field's
// getter is written once.
template <class Get>
ParticleField field(std::string name, std::string label, std::string unit, Get get) {
  ParticleField f;
  f.name = std::move(name);
  f.label = std::move(label);
  f.unit = std::move(unit);
  f.get2 = get;
  f.get3 = get;
  return f;
}

template <class Get>
ParticleField vector_field(std::string name, std::string label, std::string unit, Get get) {
  ParticleField f = field(std::move(name), std::move(label), std::move(unit), get);
  f.components = 3;
  f.colour = false;
  return f;
}

template <class V>
void put_vector(const V& v, double* out) {
  for (int d = 0; d < 3; ++d) out[d] = d < v.size() ? v[d] : 0.0;
}

std::vector<ParticleField> make_fields() {
  std::vector<ParticleField> f;
  f.push_back(field("density", "density \u03C1", "m L^-d",
                    [](const auto& p, std::size_t a, double* out) { *out = p.rho[a]; }));
  f.push_back(field("pilot_density", "pilot density \u03C1\u0302", "m L^-d",
                    [](const auto& p, std::size_t a, double* out) { *out = p.rho_pilot[a]; }));
  f.push_back(field("cohesive_density", "cohesive density \u03C1\u0304", "m L^-d",
                    [](const auto& p, std::size_t a, double* out) { *out = p.rho_bar[a]; }));
  f.push_back(field("smoothing_length", "smoothing length h", "L",
                    [](const auto& p, std::size_t a, double* out) { *out = p.h[a]; }));
  f.push_back(vector_field("velocity", "velocity v", "L tau^-1",
                           [](const auto& p, std::size_t a, double* out) { put_vector(p.v[a], out); }));
  ParticleField speed = field("speed", "speed |v|", "L tau^-1", [](const auto& p, std::size_t a,
                                                                    double* out) {
    *out = p.v[a].norm();
  });
  speed.in_snapshots = false;
  speed.length_of = "velocity";
  f.push_back(speed);
  f.push_back(field("temperature", "temperature T", "L^2 tau^-2 (k_B = 1)",
                    [](const auto& p, std::size_t a, double* out) { *out = p.T[a]; }));
  f.push_back(field("internal_energy", "internal energy U", "L^2 tau^-2",
                    [](const auto& p, std::size_t a, double* out) { *out = p.U[a]; }));
  f.push_back(field("pressure", "pressure p", "m L^(2-d) tau^-2",
                    [](const auto& p, std::size_t a, double* out) { *out = p.p[a]; }));
  f.push_back(field("mass", "mass m", "m",
                    [](const auto& p, std::size_t a, double* out) { *out = p.m[a]; }));
  ParticleField id = field("id", "particle id", "", [](const auto& p, std::size_t a, double* out) {
    *out = static_cast<double>(p.id[a]);
  });
  id.integer = true;
  id.colour = false;
  f.push_back(id);
  return f;
}

}  // namespace

const std::vector<ParticleField>& particle_fields() {
  static const std::vector<ParticleField> fields = make_fields();
  return fields;
}

const ParticleField* find_field(const std::string& name) {
  for (const auto& f : particle_fields())
    if (f.name == name) return &f;
  return nullptr;
}

std::vector<std::string> colour_field_names() {
  std::vector<std::string> names;
  for (const auto& f : particle_fields())
    if (f.colour) names.push_back(f.name);
  return names;
}

template <int D>
std::vector<double> field_values(const ParticleField& field, const Particles<D>& p) {
  const std::size_t n = p.size(), k = static_cast<std::size_t>(field.components);
  std::vector<double> values(n * k);
  const FieldGetter<D> get = field.getter<D>();
  for (std::size_t a = 0; a < n; ++a) get(p, a, values.data() + a * k);
  return values;
}

template std::vector<double> field_values<2>(const ParticleField&, const Particles<2>&);
template std::vector<double> field_values<3>(const ParticleField&, const Particles<3>&);

}  // namespace sphdrop::io
