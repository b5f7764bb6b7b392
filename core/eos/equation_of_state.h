// Every equation of state the engine can run with (`fluid.eos`). The engine is instantiated
// once per entry of EquationOfState and dispatched once, when a Simulation is built. A new
// equation of state is one header with VanDerWaals's engine interface (name, from_constants,
// attraction, density_limit, heat_capacity, repulsive_pressure, temperature, internal_energy),
// one entry in the variant below, and its constants in the schema table.
#pragma once

#include "core/eos/van_der_waals.h"

#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace sphdrop {

using EquationOfState = std::variant<VanDerWaals>;

namespace detail {
template <std::size_t I = 0>
EquationOfState make_eos(const std::string& name,
                         const std::function<double(const std::string&)>& constant) {
  if constexpr (I < std::variant_size_v<EquationOfState>) {
    using Eos = std::variant_alternative_t<I, EquationOfState>;
    if (name == Eos::name) return Eos::from_constants(constant);
    return make_eos<I + 1>(name, constant);
  } else {
    throw std::invalid_argument("unknown equation of state '" + name + "'");
  }
}
template <std::size_t... I>
std::vector<std::string> eos_names_of(std::index_sequence<I...>) {
  return {std::variant_alternative_t<I, EquationOfState>::name...};
}
}  // namespace detail

/// The equation of state named `name`, its constants read by `constant("a")` etc.
inline EquationOfState make_equation_of_state(
    const std::string& name, const std::function<double(const std::string&)>& constant) {
  return detail::make_eos(name, constant);
}

/// The names of every equation of state, the first being the default.
inline std::vector<std::string> equation_of_state_names() {
  return detail::eos_names_of(std::make_index_sequence<std::variant_size_v<EquationOfState>>{});
}

/// The name of the one held.
inline std::string name_of(const EquationOfState& eos) {
  return std::visit([](const auto& e) { return std::string(e.name); }, eos);
}

}  // namespace sphdrop
