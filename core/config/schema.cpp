#include "core/config/schema.h"

#include "core/eos/equation_of_state.h"
#include "core/io/fields.h"
#include "core/kernels/kernels.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace sphdrop::config {

namespace {

Param make(std::string path, Kind kind, json def, std::string desc) {
  Param p;
  p.path = std::move(path);
  p.kind = kind;
  p.default_value = std::move(def);
  p.description = std::move(desc);
  return p;
}

Param number(std::string path, double def, double min, double max, std::string desc,
             bool exclusive_min = false) {
  Param p = make(std::move(path), Kind::Number, def, std::move(desc));
  p.min = min;
  p.max = max;
  p.exclusive_min = exclusive_min;
  return p;
}

Param integer(std::string path, long long def, long long min, long long max, std::string desc) {
  Param p = make(std::move(path), Kind::Integer, def, std::move(desc));
  p.min = static_cast<double>(min);
  p.max = static_cast<double>(max);
  return p;
}

Param choice(std::string path, std::string def, std::vector<std::string> choices,
             std::string desc) {
  Param p = make(std::move(path), Kind::Enum, def, std::move(desc));
  p.choices = std::move(choices);
  return p;
}

Param boolean(std::string path, bool def, std::string desc) {
  return make(std::move(path), Kind::Boolean, def, std::move(desc));
}

Param optional_string(std::string path, std::string desc) {
  return make(std::move(path), Kind::OptionalString, nullptr, std::move(desc));
}

Param int_array(std::string path, json def, int min_items, int max_items, long long min,
                long long max, std::string desc) {
  Param p = make(std::move(path), Kind::IntArray, std::move(def), std::move(desc));
  p.min_items = min_items;
  p.max_items = max_items;
  p.min = static_cast<double>(min);
  p.max = static_cast<double>(max);
  return p;
}

Param optional_numbers(std::string path, int items, std::string desc) {
  Param p = make(std::move(path), Kind::OptionalNumberArray, nullptr, std::move(desc));
  p.min_items = items;
  p.max_items = items;
  return p;
}

std::vector<Param> build_table() {
  return {
      integer("dimension", 2, 2, 3, "Spatial dimension: 2 (the paper) or 3."),
      // fluid
      choice("fluid.eos", equation_of_state_names().front(), equation_of_state_names(),
             "Equation of state: `van_der_waals` (paper eqs. 7-8, split into the repulsive "
             "pressure and the cohesive force as in Nugent & Posch 2000), constants below."),
      number("fluid.a", 2.0, 0.0, 1e3, "van der Waals attraction constant a/m^2 (paper: 2).",
             true),
      number("fluid.b", 0.5, 0.0, 1e3,
             "van der Waals co-volume b/m (paper: 0.5); densities must stay below 1/b.", true),
      number("fluid.k_B", 1.0, 0.0, 1e3, "Boltzmann constant per unit mass k_B/m (paper: 1).",
             true),
      integer("fluid.dof", 2, 1, 12,
              "Degrees of freedom xi in U = (xi/2) k_B T - a rho_bar (2 in 2-D, 3 in 3-D)."),
      number("fluid.shear_viscosity", 1.0, 0.0, 1e4, "Shear viscosity eta (paper: 1; 0.012-12 in "
             "the oscillation runs)."),
      number("fluid.bulk_viscosity", 0.1, 0.0, 1e4, "Bulk viscosity zeta (paper: 0.1)."),
      number("fluid.conductivity", 5.0, 0.0, 1e4, "Heat conductivity kappa (paper: 5)."),
      // initial
      int_array("initial.lattice", json::array({30, 30}), 2, 3, 1, 2000,
                "Particles per side of the initial square (cubic in 3-D) lattice; its length "
                "must equal `dimension`."),
      choice("initial.shape", "square", {"square", "round"},
             "Which lattice sites hold a particle: `square` every one (the paper's square; a "
             "cube in 3-D); `round` those inside the disc (ball in 3-D; an ellipse or ellipsoid "
             "when the sides differ) inscribed in the lattice, a start near the drop's final "
             "shape that releases less energy as it forms."),
      number("initial.spacing", 0.75, 0.0, 1e3, "Lattice spacing Delta s (paper: 0.75).", true),
      number("initial.mass", 1.0, 0.0, 1e6, "Mass of every particle (paper: 1).", true),
      number("initial.temperature", 0.2, 0.0, 1e3, "Initial temperature T0 (paper: 0.2).", true),
      optional_string("initial.from_checkpoint",
                      "Start from this checkpoint file (a `checkpoint.bin` of an earlier run) "
                      "instead of a lattice; the lattice keys are then ignored."),
      optional_string("initial.from_job",
                      "Service only: start from the final checkpoint of another job (its jobID)."),
      number("initial.aspect_ratio", 1.0, 1.0, 20.0,
             "Elliptic deformation a/b of eq. 16 applied at start (x/(1+e), y(1+e), "
             "(1+e)^2 = a/b) after moving to the centre of mass and setting v = 0. 1 = none."),
      choice("initial.deformation", "instant", {"instant", "incremental", "impulse"},
             "How the drop reaches a/b = `aspect_ratio`: `instant` maps the positions by eq. 16 "
             "in one go (as printed); `incremental` applies eq. 16 in `deformation_increments` "
             "equal log-strain steps, each followed by `deformation_relax_steps` steps of "
             "dynamics and v = 0; `impulse` gives the drop the pure-strain velocity "
             "v = alpha (-x, y), alpha found so that its first maximum elongation is a/b, and "
             "releases it at rest from there (see docs/validation.md)."),
      integer("initial.deformation_increments", 60, 1, 10000,
              "Number of strain increments of the `incremental` deformation."),
      integer("initial.deformation_relax_steps", 40, 0, 100000,
              "Time steps of relaxation after each strain increment (`incremental`)."),
      // kernel
      choice("kernel.type", kernel_names().front(), kernel_names(),
             "Smoothing kernel, h its support radius: `lucy` (Lucy 1977, the paper's quartic) "
             "or `wendland_c2` (Wendland 1995; Dehnen & Aly 2012: no pairing instability)."),
      number("kernel.dilation", 3.0, 0.0, 20.0, "D in h0 = D * spacing (pilot smoothing length).",
             true),
      number("kernel.adke.k", 1.0, 0.0, 10.0, "ADKE scale factor k in lambda = k (rho_hat/g)^-eps.",
             true),
      number("kernel.adke.sensitivity", 0.0, 0.0, 1.0,
             "ADKE sensitivity eps (0 = fixed kernel h = k h0)."),
      choice("kernel.adke.sign", "literal", {"literal", "inverted"},
             "`literal`: lambda = k (rho_hat/g)^(-eps) as printed (eq. 14); `inverted`: "
             "lambda = k (rho_hat/g)^(+eps), smaller kernels where the density is low."),
      boolean("kernel.adke.grad_h", false,
              "Keep the terms from dh_a/dx (through the pilot density with fixed h0 and the "
              "geometric mean) in the cohesive force, the pressure force and the work terms, so "
              "that the forces are minus the gradient of the conserved energy (docs/physics.md); "
              "false = the paper, which keeps none."),
      number("kernel.cohesion_range", 2.0, 1.0, 10.0,
             "H/h, the range of the cohesive kernel relative to h (paper: H = 2h)."),
      number("kernel.cohesion_length", 0.0, 0.0, 1e3,
             "Absolute range H of the cohesive kernel, the same for every pair, instead of "
             "H_ab = cohesion_range * h_ab; 0 = relative (the paper). With it H stays fixed "
             "while h and the spacing change (convergence at fixed physics); with ADKE only "
             "the repulsive kernel h adapts, and the cohesive force is exactly -grad of "
             "-a sum m rho_bar without grad-h terms. Must exceed the spacing."),
      number("kernel.neighbor_skin", 0.3, 0.0, 10.0,
             "Verlet skin added to the neighbour-list radius, in units of spacing; the list is "
             "rebuilt when any particle's motion or kernel growth uses up half of it."),
      choice("kernel.neighbor_list", "indices", {"indices", "coded"},
             "How the neighbour lists are stored: `indices`, 4 bytes a pair; `coded`, the gaps "
             "between sorted indices in 2 bytes, a run of consecutive indices (a lattice's "
             "row) in 2 bytes: about a fifth of the lists' memory at a lattice's start, decoded "
             "before each pass (2-D 3 % slower, 3-D as fast: docs/performance.md). The results "
             "are the same to the bit."),
      choice("kernel.pair_records", "stored", {"stored", "marked"},
             "How the density pass hands its pairs within h_ab to the gradient and stress "
             "passes: `stored`, each pair's indices and kernel factor (16 bytes a pair); "
             "`marked`, one bit per listed pair, the later passes computing the distance and "
             "the kernel again (about 0.7 KB less a particle in 3-D; 3-D 12 %, 2-D 17 % "
             "slower). With `kernel.neighbor_list: coded` a 3-D run of 10^6 particles takes "
             "under 1 KB a particle (docs/performance.md). The results are the same to the bit."),
      // physics
      choice("physics.energy_form", "asymmetric", {"symmetric", "asymmetric"},
             "Work term of the energy equation: `symmetric` 1/2 sum (S_a/rho_a^2 + S_b/rho_b^2) "
             ": v_ab grad W (the pair-symmetric split); `asymmetric` (S_a/rho_a^2) : sum v_ab grad W, "
             "the default: its pressure work is proportional to the particle's own T, so a "
             "compressed particle always heats (docs/physics.md: the symmetric form lets "
             "runs die with a negative temperature)."),
      choice("physics.second_derivatives", "two_pass", {"two_pass", "one_pass"},
             "Viscosity and heat conduction: `two_pass` as the divergence of per-particle "
             "velocity and temperature gradients (the paper; blind to particle-to-particle "
             "alternation); `one_pass` as pair terms (Espanol & Revenga 2003 viscosity with "
             "shear and bulk parts, Cleary & Monaghan 1999 conduction), exactly "
             "energy-conserving per pair; needs bulk_viscosity <= (1 + 2/dimension) "
             "shear_viscosity. Its pair viscosity dissipates eta |grad v|^2, not 2 eta e:e: "
             "a free drop's capillary mode (irrotational strain) is damped at 0.4 of the "
             "Newtonian rate (docs/validation.md, study 2)."),
      // time
      number("time.dt", 0.005, 0.0, 10.0, "Fixed time step (paper: 0.005).", true),
      integer("time.steps", 130000, 0, 100000000, "Number of time steps (paper: 130000)."),
      choice("time.integrator", "kdk", {"kdk", "midpoint"},
             "`kdk`: kick-drift-kick leapfrog with predicted velocities (2nd order, one force "
             "evaluation per step); `midpoint`: RK2 midpoint (2nd order, two evaluations)."),
      // output
      integer("output.energy_every", 100, 1, 100000000, "Steps between rows of energy.csv."),
      integer("output.snapshot_every", 5000, 0, 100000000,
              "Steps between particle snapshots (.vtp); 0 = first and last only."),
      integer("output.frame_every", 1000, 0, 100000000,
              "Steps between PNG frames; 0 = no frames except the last."),
      integer("output.checkpoint_every", 10000, 0, 100000000,
              "Steps between checkpoints; 0 = only at the end."),
      boolean("output.keep_checkpoints", false,
              "Keep numbered checkpoints (checkpoint_NNNNNNNN.bin) besides checkpoint.bin."),
      boolean("output.frames", true, "Write PNG frames, energy.png and shape.png."),
      boolean("output.movie", true,
              "With `frames`: encode the frames into movie.mp4 (H.264) at the end of the run, by "
              "the `ffmpeg` program; without ffmpeg the run still succeeds and says why."),
      integer("output.movie_fps", 10, 1, 120, "Frames per second of movie.mp4."),
      integer("output.frame.width", 800, 16, 8192, "Frame width in pixels."),
      integer("output.frame.height", 800, 16, 8192, "Frame height in pixels."),
      choice("output.frame.style", "paper", {"paper", "field"},
             "`paper`: black discs on white like the paper's figures; `field`: discs coloured by "
             "`color_by` with a colour bar."),
      choice("output.frame.color_by", io::colour_field_names().front(), io::colour_field_names(),
             "Particle field that colours the discs in the `field` style."),
      choice("output.frame.colormap", "viridis", {"viridis", "magma", "inferno", "plasma"},
             "Perceptual colour map for the `field` style."),
      optional_numbers("output.frame.limits", 2,
                       "Colour limits [lo, hi]; null = taken from the first frame and kept."),
      optional_numbers("output.frame.view", 4,
                       "View box [xmin, xmax, ymin, ymax]; null = initial extent plus a margin, "
                       "fixed for the whole run."),
      number("output.frame.particle_radius", 0.0, 0.0, 1e3,
             "Disc radius in data units; 0 = 0.4 * spacing."),
      choice("output.frame.view3d", "auto", {"auto", "slice", "lit", "half_cut"},
             "3-D runs: `slice` draws the particles within `slice.half_width` of the plane z = z0 as discs; "
             "`lit` lit, depth-tested spheres seen from `camera`; `half_cut` the same with the "
             "front half removed; `auto` = slice frames, slice and lit panels in sheets."),
      number("output.frame.camera.azimuth", 35.0, -360.0, 360.0,
             "Lit views: camera azimuth in degrees about the y axis, from +z towards +x."),
      number("output.frame.camera.elevation", 25.0, -90.0, 90.0,
             "Lit views: camera elevation in degrees above the x-z plane."),
      number("output.frame.camera.distance", 0.0, 0.0, 1e6,
             "Lit views: camera distance from the drop's centre of mass; 0 = fit the drop."),
      number("output.frame.slice.offset", 0.0, -1e6, 1e6,
             "Slice: z0 minus the centre of mass's z (0 = through the centre of mass)."),
      number("output.frame.slice.half_width", 0.0, 0.0, 1e6,
             "Slice: half thickness of the slab about z0; 0 = the lattice spacing."),
      choice("output.frame.overlay.smoothing_length", "off", {"off", "sample", "all"},
             "Overlay: circles of radius h_a on about 25 particles (`sample`) or all."),
      boolean("output.frame.overlay.velocity", false, "Overlay: velocity arrows with a key."),
      boolean("output.frame.overlay.ellipse", false,
              "Overlay: the ellipse of the inertia tensor, with a, b and a/b printed."),
      boolean("output.frame.overlay.interface", false,
              "Overlay: the interface layer (density below 0.95 of the bulk's) marked."),
  };
}

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::stringstream ss(path);
  std::string item;
  while (std::getline(ss, item, '.')) parts.push_back(item);
  return parts;
}

std::string pointer_of(const std::string& prefix, const std::string& path) {
  std::string out = prefix;
  for (const auto& part : split_path(path)) out += "/" + part;
  return out;
}

std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string bound_text(const Param& p) {
  std::string lo = format_number(p.min), hi = format_number(p.max);
  return std::string(p.exclusive_min ? "(" : "[") + lo + ", " + hi + "]";
}

const json* lookup(const json& doc, const std::string& path) {
  const json* node = &doc;
  for (const auto& part : split_path(path)) {
    if (!node->is_object()) return nullptr;
    auto it = node->find(part);
    if (it == node->end()) return nullptr;
    node = &*it;
  }
  return node;
}

json& make_slot(json& doc, const std::string& path) {
  json* node = &doc;
  for (const auto& part : split_path(path)) {
    if (!node->is_object()) *node = json::object();
    node = &(*node)[part];
  }
  return *node;
}

bool is_integral(const json& v) {
  if (v.is_number_integer()) return true;
  if (v.is_number_float()) {
    double d = v.get<double>();
    return std::isfinite(d) && std::floor(d) == d && std::fabs(d) < 9e15;
  }
  return false;
}

void check_value(const Param& p, const json& v, const std::string& ptr,
                 std::vector<Problem>& out) {
  auto fail = [&](std::string why) { out.push_back({ptr, std::move(why)}); };
  auto in_bounds = [&](double d) {
    return (p.exclusive_min ? d > p.min : d >= p.min) && d <= p.max;
  };
  switch (p.kind) {
    case Kind::Number:
      if (!v.is_number()) return fail("must be a number");
      if (!std::isfinite(v.get<double>())) return fail("must be finite");
      if (!in_bounds(v.get<double>())) return fail("must be in " + bound_text(p));
      return;
    case Kind::Integer:
      if (!is_integral(v)) return fail("must be an integer");
      if (!in_bounds(v.get<double>())) return fail("must be in " + bound_text(p));
      return;
    case Kind::Boolean:
      if (!v.is_boolean()) return fail("must be true or false");
      return;
    case Kind::Enum: {
      if (!v.is_string()) return fail("must be a string");
      for (const auto& c : p.choices)
        if (v.get<std::string>() == c) return;
      std::string list;
      for (const auto& c : p.choices) list += (list.empty() ? "" : ", ") + c;
      return fail("must be one of: " + list);
    }
    case Kind::OptionalString:
      if (v.is_null()) return;
      if (!v.is_string() || v.get<std::string>().empty())
        return fail("must be null or a non-empty string");
      return;
    case Kind::IntArray: {
      if (!v.is_array()) return fail("must be an array of integers");
      if (static_cast<int>(v.size()) < p.min_items || static_cast<int>(v.size()) > p.max_items)
        return fail("must have " + std::to_string(p.min_items) + " to " +
                    std::to_string(p.max_items) + " entries");
      for (size_t i = 0; i < v.size(); ++i) {
        if (!is_integral(v[i]))
          out.push_back({ptr + "/" + std::to_string(i), "must be an integer"});
        else if (!in_bounds(v[i].get<double>()))
          out.push_back({ptr + "/" + std::to_string(i), "must be in " + bound_text(p)});
      }
      return;
    }
    case Kind::OptionalNumberArray: {
      if (v.is_null()) return;
      if (!v.is_array() || static_cast<int>(v.size()) != p.min_items)
        return fail("must be null or an array of " + std::to_string(p.min_items) + " numbers");
      for (size_t i = 0; i < v.size(); ++i)
        if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
          out.push_back({ptr + "/" + std::to_string(i), "must be a finite number"});
      return;
    }
  }
}

// Keys of objects that are groups of parameters ("fluid", "kernel.adke", ...).
std::set<std::string> group_paths() {
  std::set<std::string> groups;
  for (const auto& p : parameters()) {
    auto parts = split_path(p.path);
    std::string prefix;
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      prefix += (i ? "." : "") + parts[i];
      groups.insert(prefix);
    }
  }
  return groups;
}

void check_unknown_keys(const json& node, const std::string& path, const std::string& prefix,
                        const std::set<std::string>& groups, std::vector<Problem>& out) {
  for (auto it = node.begin(); it != node.end(); ++it) {
    std::string child = path.empty() ? it.key() : path + "." + it.key();
    if (groups.count(child)) {
      if (!it->is_object())
        out.push_back({pointer_of(prefix, child), "must be an object"});
      else
        check_unknown_keys(*it, child, prefix, groups, out);
    } else if (!find_parameter(child)) {
      out.push_back({pointer_of(prefix, child), "unknown key"});
    }
  }
}

void check_cross_fields(const json& doc, const std::string& prefix, std::vector<Problem>& out) {
  const int dim = doc["dimension"].get<int>();
  const auto& lattice = doc["initial"]["lattice"];
  if (static_cast<int>(lattice.size()) != dim)
    out.push_back({pointer_of(prefix, "initial.lattice"),
                   "must have " + std::to_string(dim) + " entries for dimension " +
                       std::to_string(dim)});
  if (!doc["initial"]["from_checkpoint"].is_null() && !doc["initial"]["from_job"].is_null())
    out.push_back({pointer_of(prefix, "initial.from_job"),
                   "cannot be combined with initial.from_checkpoint"});
  const auto& limits = doc["output"]["frame"]["limits"];
  if (limits.is_array() && !(limits[0].get<double>() < limits[1].get<double>()))
    out.push_back({pointer_of(prefix, "output.frame.limits"), "needs lo < hi"});
  const auto& view = doc["output"]["frame"]["view"];
  if (view.is_array() && !(view[0].get<double>() < view[1].get<double>() &&
                           view[2].get<double>() < view[3].get<double>()))
    out.push_back({pointer_of(prefix, "output.frame.view"), "needs xmin < xmax and ymin < ymax"});
  if (doc["physics"]["second_derivatives"] == "one_pass") {
    const double eta = doc["fluid"]["shear_viscosity"].get<double>();
    const double zeta = doc["fluid"]["bulk_viscosity"].get<double>();
    if (zeta > (1.0 + 2.0 / dim) * eta)
      out.push_back({pointer_of(prefix, "physics.second_derivatives"),
                     "one_pass needs fluid.bulk_viscosity <= (1 + 2/dimension) * "
                     "fluid.shear_viscosity (else its pair dissipation can be negative)"});
  }
  const double length = doc["kernel"]["cohesion_length"].get<double>();
  if (length > 0 && !(length > doc["initial"]["spacing"].get<double>()))
    out.push_back({pointer_of(prefix, "kernel.cohesion_length"),
                   "must exceed initial.spacing (or be 0 for H = cohesion_range * h)"});
  double n = 1;
  for (const auto& side : lattice) n *= side.get<double>();
  if (n > 5e7) out.push_back({pointer_of(prefix, "initial.lattice"), "more than 5e7 particles"});
}

}  // namespace

ConfigError::ConfigError(std::vector<Problem> problems)
    : std::runtime_error([&] {
        std::string msg;
        for (const auto& p : problems)
          msg += (msg.empty() ? "" : "; ") + (p.pointer.empty() ? "/" : p.pointer) + ": " +
                 p.detail;
        return msg;
      }()),
      problems_(std::move(problems)) {}

const std::vector<Param>& parameters() {
  static const std::vector<Param> table = build_table();
  return table;
}

const Param* find_parameter(const std::string& path) {
  for (const auto& p : parameters())
    if (p.path == path) return &p;
  return nullptr;
}

json defaults() {
  json doc = json::object();
  for (const auto& p : parameters()) make_slot(doc, p.path) = p.default_value;
  return doc;
}

Checked check(const json& input, const std::string& prefix) {
  Checked out;
  std::vector<Problem>& problems = out.problems;
  if (!input.is_object()) {
    problems.push_back({prefix, "the configuration must be a JSON object"});
    return out;
  }
  check_unknown_keys(input, "", prefix, group_paths(), problems);
  json doc = defaults();
  for (const auto& p : parameters()) {
    const json* v = lookup(input, p.path);
    if (!v) continue;
    const size_t before = problems.size();
    check_value(p, *v, pointer_of(prefix, p.path), problems);
    if (problems.size() != before) continue;
    json value = *v;
    if (p.kind == Kind::Integer) value = static_cast<long long>(value.get<double>());
    if (p.kind == Kind::IntArray)
      for (auto& e : value) e = static_cast<long long>(e.get<double>());
    if (p.kind == Kind::Number) value = value.get<double>();
    make_slot(doc, p.path) = std::move(value);
  }
  if (problems.empty()) check_cross_fields(doc, prefix, problems);
  if (problems.empty()) out.normalised = std::move(doc);
  return out;
}

std::vector<Problem> validate(const json& input, const std::string& prefix) {
  return check(input, prefix).problems;
}

json normalise(const json& input, const std::string& prefix) {
  Checked checked = check(input, prefix);
  if (!checked.valid()) throw ConfigError(std::move(checked.problems));
  return std::move(checked.normalised);
}

json with_defaults(const json& doc) {
  json out = defaults();
  for (const auto& p : parameters())
    if (const json* v = lookup(doc, p.path)) make_slot(out, p.path) = *v;
  return out;
}

void apply_override(json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError({{"", "--set needs key.path=value, got '" + assignment + "'"}});
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  if (!find_parameter(key)) throw ConfigError({{pointer_of("", key), "unknown key"}});
  json value;
  try {
    value = json::parse(text);
  } catch (const json::parse_error&) {
    value = text;
  } catch (const json::out_of_range&) {  // 1e999: JSON, but no double holds it
    throw ConfigError({{pointer_of("", key), "number out of range: " + text}});
  }
  make_slot(doc, key) = value;
}

json json_schema() {
  json root = {{"$schema", "https://json-schema.org/draft/2020-12/schema"},
               {"title", "sphdrop run configuration"},
               {"type", "object"},
               {"additionalProperties", false},
               {"properties", json::object()}};
  for (const auto& p : parameters()) {
    json* node = &root;
    auto parts = split_path(p.path);
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
      json& child = (*node)["properties"][parts[i]];
      if (child.is_null())
        child = {{"type", "object"}, {"additionalProperties", false},
                 {"properties", json::object()}};
      node = &child;
    }
    json s = {{"description", p.description}, {"default", p.default_value}};
    switch (p.kind) {
      case Kind::Number:
      case Kind::Integer:
        s["type"] = p.kind == Kind::Number ? "number" : "integer";
        s[p.exclusive_min ? "exclusiveMinimum" : "minimum"] = p.min;
        s["maximum"] = p.max;
        break;
      case Kind::Boolean: s["type"] = "boolean"; break;
      case Kind::Enum:
        s["type"] = "string";
        s["enum"] = p.choices;
        break;
      case Kind::OptionalString: s["type"] = json::array({"string", "null"}); break;
      case Kind::IntArray:
        s["type"] = "array";
        s["items"] = {{"type", "integer"}, {"minimum", p.min}, {"maximum", p.max}};
        s["minItems"] = p.min_items;
        s["maxItems"] = p.max_items;
        break;
      case Kind::OptionalNumberArray:
        s["type"] = json::array({"array", "null"});
        s["items"] = {{"type", "number"}};
        s["minItems"] = p.min_items;
        s["maxItems"] = p.max_items;
        break;
    }
    (*node)["properties"][parts.back()] = s;
  }
  return root;
}

std::string markdown_reference() {
  std::ostringstream os;
  os << "| key | type | default | bounds | meaning |\n|---|---|---|---|---|\n";
  for (const auto& p : parameters()) {
    std::string type, bounds;
    switch (p.kind) {
      case Kind::Number: type = "number"; bounds = bound_text(p); break;
      case Kind::Integer: type = "integer"; bounds = bound_text(p); break;
      case Kind::Boolean: type = "boolean"; break;
      case Kind::Enum:
        type = "string";
        for (const auto& c : p.choices) bounds += (bounds.empty() ? "" : " \\| ") + c;
        break;
      case Kind::OptionalString: type = "string or null"; break;
      case Kind::IntArray:
        type = "integer array";
        bounds = std::to_string(p.min_items) + "-" + std::to_string(p.max_items) + " items in " +
                 bound_text(p);
        break;
      case Kind::OptionalNumberArray:
        type = "number array or null";
        bounds = std::to_string(p.min_items) + " items";
        break;
    }
    os << "| `" << p.path << "` | " << type << " | `" << p.default_value.dump() << "` | "
       << bounds << " | " << p.description << " |\n";
  }
  return os.str();
}

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open file");
  try {
    return json::parse(in);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(path + ": not valid JSON (" + e.what() + ")");
  }
}

}  // namespace sphdrop::config
