// The particle-field registry: getters read the right arrays, the snapshot writer and reader,
// the frames and the schema's color_by choices follow it.
#include "core/config/schema.h"
#include "core/io/fields.h"
#include "core/io/vtp.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <set>

using namespace sphdrop;

namespace {
template <int D>
Particles<D> two_particles() {
  Particles<D> p;
  p.resize(2);
  for (std::size_t a = 0; a < 2; ++a) {
    p.rho[a] = 1.5 + a;
    p.rho_pilot[a] = 1.4 + a;
    p.rho_bar[a] = 1.3 + a;
    p.h[a] = 2.0 + a;
    p.T[a] = 0.2 + a;
    p.U[a] = -3.0 + a;
    p.p[a] = 0.7 + a;
    p.m[a] = 1.0 + a;
    p.id[a] = 40 + static_cast<long long>(a);
    for (int d = 0; d < D; ++d) p.v[a][d] = 3.0 * (d + 1) + a;
  }
  return p;
}
}  // namespace

TEMPLATE_TEST_CASE_SIG("every field's getter reads its quantity", "[fields]", ((int D), D), 2, 3) {
  const Particles<D> p = two_particles<D>();
  auto values = [&](const char* name) {
    const io::ParticleField* f = io::find_field(name);
    REQUIRE(f);
    return io::field_values(*f, p);
  };
  CHECK(values("density") == std::vector<double>{1.5, 2.5});
  CHECK(values("pilot_density") == std::vector<double>{1.4, 2.4});
  CHECK(values("cohesive_density") == std::vector<double>{1.3, 2.3});
  CHECK(values("smoothing_length") == std::vector<double>{2.0, 3.0});
  CHECK(values("temperature") == std::vector<double>{0.2, 1.2});
  CHECK(values("internal_energy") == std::vector<double>{-3.0, -2.0});
  CHECK(values("pressure") == std::vector<double>{0.7, 1.7});
  CHECK(values("mass") == std::vector<double>{1.0, 2.0});
  CHECK(values("id") == std::vector<double>{40, 41});
  const auto v = values("velocity");
  REQUIRE(v.size() == 6);
  CHECK(v[0] == 3.0);
  CHECK(v[1] == 6.0);
  CHECK(v[2] == (D == 3 ? 9.0 : 0.0));
  CHECK(values("speed")[1] == Approx(p.v[1].norm()));
  CHECK(io::find_field("nonsense") == nullptr);
}

TEST_CASE("every field has a label and a unit, and names are unique", "[fields]") {
  std::set<std::string> names;
  for (const auto& f : io::particle_fields()) {
    CAPTURE(f.name);
    CHECK(names.insert(f.name).second);
    CHECK_FALSE(f.label.empty());
    CHECK((f.components == 1 || f.components == 3));
    CHECK(f.get2);
    CHECK(f.get3);
    if (!f.in_snapshots) CHECK(io::find_field(f.length_of));
    if (f.colour) CHECK(f.components == 1);
  }
}

TEST_CASE("color_by offers exactly the colour fields", "[fields][config]") {
  const config::Param* p = config::find_parameter("output.frame.color_by");
  REQUIRE(p);
  CHECK(p->choices == io::colour_field_names());
  CHECK(p->default_value == "density");
}

TEST_CASE("a snapshot read back gives every colour field to the frame", "[fields]") {
  const Particles<2> p = two_particles<2>();
  io::Snapshot s;
  s.points = {0, 0, 0, 1, 0, 0};
  for (const auto& f : io::particle_fields())
    if (f.in_snapshots) s.arrays.push_back({f.name, f.components, io::field_values(f, p), f.integer});
  const auto path = std::filesystem::temp_directory_path() / "sphdrop-test-fields.vtp";
  io::write_vtp(path, s);
  const FrameData frame = io::to_frame(io::read_vtp(path));
  for (const auto& name : io::colour_field_names()) {
    CAPTURE(name);
    REQUIRE(frame.fields.count(name) == 1);
    CHECK(frame.fields.at(name) == io::field_values(*io::find_field(name), p));
  }
}
