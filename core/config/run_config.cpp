#include "core/config/run_config.h"

#include "core/scenarios.h"

namespace sphdrop {

RunConfig RunConfig::from_json(const config::json& input) {
  return from_normalised(config::normalise(input));
}

const RunConfig& RunConfig::defaults() {
  static const RunConfig all_defaults = from_json(config::json::object());
  return all_defaults;
}

PhysicsParams default_physics_params() { return RunConfig::defaults().physics; }

RunConfig RunConfig::from_normalised(const config::json& normalised) {
  try {
    return read(config::with_defaults(normalised));
  } catch (const config::json::exception& e) {
    throw config::ConfigError({{"", std::string("not a normalised configuration: ") + e.what()}});
  }
}

RunConfig RunConfig::read(const config::json& document) {
  RunConfig c;
  c.normalised = document;
  const auto& j = c.normalised;
  auto& ph = c.physics;
  ph.dimension = j["dimension"];
  const auto& f = j["fluid"];
  ph.eos = make_equation_of_state(f["eos"].get<std::string>(), [&](const std::string& key) {
    return f.at(key).get<double>();
  });
  ph.shear_viscosity = f["shear_viscosity"];
  ph.bulk_viscosity = f["bulk_viscosity"];
  ph.conductivity = f["conductivity"];

  const auto& in = j["initial"];
  c.initial.lattice = in["lattice"].get<std::vector<int>>();
  c.initial.shape = in["shape"] == "round" ? LatticeShape::Round : LatticeShape::Square;
  c.initial.spacing = in["spacing"];
  c.initial.mass = in["mass"];
  c.initial.temperature = in["temperature"];
  if (!in["from_checkpoint"].is_null()) c.initial.from_checkpoint = in["from_checkpoint"];
  if (!in["from_job"].is_null()) c.initial.from_job = in["from_job"];
  c.initial.aspect_ratio = in["aspect_ratio"];
  c.initial.deformation = in["deformation"] == "incremental" ? DeformationMethod::Incremental
                          : in["deformation"] == "impulse"   ? DeformationMethod::Impulse
                                                             : DeformationMethod::Instant;
  c.initial.deformation_increments = in["deformation_increments"];
  c.initial.deformation_relax_steps = in["deformation_relax_steps"];

  const auto& k = j["kernel"];
  ph.kernel = k["type"].get<std::string>();
  ph.h0 = k["dilation"].get<double>() * c.initial.spacing;
  ph.adke_k = k["adke"]["k"];
  ph.adke_eps = k["adke"]["sensitivity"];
  ph.adke_inverted = k["adke"]["sign"] == "inverted";
  ph.adke_grad_h = k["adke"]["grad_h"];
  ph.cohesion_range = k["cohesion_range"];
  ph.cohesion_length = k["cohesion_length"];
  ph.neighbor_skin = k["neighbor_skin"].get<double>() * c.initial.spacing;
  ph.coded_neighbor_list = k["neighbor_list"] == "coded";
  ph.marked_pair_records = k["pair_records"] == "marked";
  ph.energy_form =
      j["physics"]["energy_form"] == "asymmetric" ? EnergyForm::Asymmetric : EnergyForm::Symmetric;
  ph.second_derivatives = j["physics"]["second_derivatives"] == "one_pass"
                              ? SecondDerivatives::OnePass
                              : SecondDerivatives::TwoPass;
  ph.dt = j["time"]["dt"];
  ph.integrator =
      j["time"]["integrator"] == "midpoint" ? Integrator::Midpoint : Integrator::KickDriftKick;
  c.steps = j["time"]["steps"];

  const auto& o = j["output"];
  c.output.energy_every = o["energy_every"];
  c.output.snapshot_every = o["snapshot_every"];
  c.output.frame_every = o["frame_every"];
  c.output.checkpoint_every = o["checkpoint_every"];
  c.output.keep_checkpoints = o["keep_checkpoints"];
  c.output.frames = o["frames"];
  c.output.movie = o["movie"];
  c.output.movie_fps = o["movie_fps"];
  const auto& fr = o["frame"];
  auto& fo = c.output.frame;
  fo.width = fr["width"];
  fo.height = fr["height"];
  fo.style = fr["style"];
  fo.color_by = fr["color_by"];
  fo.colormap = fr["colormap"];
  if (fr["limits"].is_array()) fo.limits = std::array<double, 2>{fr["limits"][0], fr["limits"][1]};
  if (fr["view"].is_array())
    fo.view = std::array<double, 4>{fr["view"][0], fr["view"][1], fr["view"][2], fr["view"][3]};
  fo.particle_radius = fr["particle_radius"];
  if (fo.particle_radius <= 0) fo.particle_radius = 0.4 * c.initial.spacing;
  fo.view3d = fr["view3d"];
  fo.camera_azimuth = fr["camera"]["azimuth"];
  fo.camera_elevation = fr["camera"]["elevation"];
  fo.camera_distance = fr["camera"]["distance"];
  fo.slice_offset = fr["slice"]["offset"];
  fo.slice_half_width = fr["slice"]["half_width"];
  if (fo.slice_half_width <= 0) fo.slice_half_width = c.initial.spacing;
  fo.smoothing_circles = fr["overlay"]["smoothing_length"];
  fo.velocity_arrows = fr["overlay"]["velocity"];
  fo.inertia_ellipse = fr["overlay"]["ellipse"];
  fo.interface_layer = fr["overlay"]["interface"];
  return c;
}

long RunConfig::particle_count() const { return lattice_site_count(initial); }

}  // namespace sphdrop
