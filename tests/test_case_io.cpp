// Case files: parsing, defaults, material conversions, every validation rule,
// unknown keys, wrong types, --set overrides, relative paths, round trip.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "temp_dir.hpp"

using ancfit::Case;
using ancfit::InputError;
using ancfit::parse_case;

namespace {

// The example case of interfaces.md, every key of it.
const std::string kExampleCase = R"(name = "osaka-250rpm"

[pipe]
length = 3.155             # m
outer_diameter = 0.01905   # m
inner_diameter = 0.01588   # m
density = 2160.0           # kg/m3
flooded = true

[material]
model = "mooney-rivlin"    # hookean | neo-hookean | mooney-rivlin
c10 = 4.4e7                # Pa   (or youngs_modulus + poisson_ratio)
c01 = 1.0e7                # Pa
bulk_modulus = 1.6e9       # Pa

[damping]
ratio = 0.02
reference_frequency = "clamped-clamped"   # or a number, rad/s
split = "uniform"                          # or "htun2020"

[environment]
gravity = 9.81
water_density = 1000.0
current_speed = 0.3        # m/s along +x
length_in_air = 0.26       # m

[drive]
rpm = 250.0                # about +z; negative spins the other way

[boundary]
top = "clamped"            # clamped | pinned | free
bottom = "guided"          # guided | clamped | pinned | free

[bottom_reaction]
nr_percent = 22.5
basis = "dry-weight"       # or "submerged-weight"

[hydro]
model = "crossflow"        # crossflow | table | none
fx_scale = 1.0
fy_scale = 1.75
fz_scale = 1.0
added_mass_coefficient = 1.0
drag = [[0.0, 1.0], [3.0, 1.0]]    # (spin ratio, C_D)
lift = [[0.0, 0.0], [3.0, 3.0]]    # (spin ratio, C_L)
tangential_drag = 0.0
# table = "forces.csv"             # for model = "table"

[[load]]                    # optional, repeatable
kind = "distributed"        # N per m of reference length
force = [1.0, 0.0, 0.0]
s_from = 0.0
s_to = 3.155

[[load]]
kind = "point"
s = 3.155
force = [0.0, 0.0, 0.0]
moment = [0.0, 0.0, 0.0]

[mesh]
elements = 30

[solver]
method = "steady"           # steady | transient
)";

// The message of the InputError that parsing `text` as "bad.toml" throws.
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_case(text, "bad.toml", overrides);
  } catch (const InputError& error) {
    return error.what();
  }
  return "(no error)";
}

// Every field of two cases but `source`, exactly.
void require_same_case(const Case& a, const Case& b) {
  CHECK(a.name == b.name);
  CHECK(a.pipe.length == b.pipe.length);
  CHECK(a.pipe.outer_diameter == b.pipe.outer_diameter);
  CHECK(a.pipe.inner_diameter == b.pipe.inner_diameter);
  CHECK(a.pipe.density == b.pipe.density);
  CHECK(a.pipe.flooded == b.pipe.flooded);
  CHECK(a.material.model == b.material.model);
  CHECK(a.material.youngs_modulus == b.material.youngs_modulus);
  CHECK(a.material.poisson_ratio == b.material.poisson_ratio);
  CHECK(a.material.c10 == b.material.c10);
  CHECK(a.material.c01 == b.material.c01);
  CHECK(a.material.bulk_modulus == b.material.bulk_modulus);
  CHECK(a.material.locking_cure == b.material.locking_cure);
  CHECK(a.damping.ratio == b.damping.ratio);
  CHECK(a.damping.reference == b.damping.reference);
  CHECK(a.damping.reference_frequency == b.damping.reference_frequency);
  CHECK(a.damping.split == b.damping.split);
  CHECK(a.environment.gravity == b.environment.gravity);
  CHECK(a.environment.water_density == b.environment.water_density);
  CHECK(a.environment.current_speed == b.environment.current_speed);
  CHECK(a.environment.length_in_air == b.environment.length_in_air);
  CHECK(a.drive.rpm == b.drive.rpm);
  CHECK(a.boundary.top == b.boundary.top);
  CHECK(a.boundary.bottom == b.boundary.bottom);
  CHECK(a.bottom_reaction.nr_percent == b.bottom_reaction.nr_percent);
  CHECK(a.bottom_reaction.basis == b.bottom_reaction.basis);
  CHECK(a.hydro.model == b.hydro.model);
  CHECK(a.hydro.fx_scale == b.hydro.fx_scale);
  CHECK(a.hydro.fy_scale == b.hydro.fy_scale);
  CHECK(a.hydro.fz_scale == b.hydro.fz_scale);
  CHECK(a.hydro.added_mass_coefficient == b.hydro.added_mass_coefficient);
  CHECK(a.hydro.drag == b.hydro.drag);
  CHECK(a.hydro.lift == b.hydro.lift);
  CHECK(a.hydro.tangential_drag == b.hydro.tangential_drag);
  CHECK(a.hydro.table == b.hydro.table);
  CHECK(a.hydro.table_reference_speed == b.hydro.table_reference_speed);
  CHECK(a.hydro.table_interpolation == b.hydro.table_interpolation);
  CHECK(a.hydro.table_degree == b.hydro.table_degree);
  REQUIRE(a.loads.size() == b.loads.size());
  for (std::size_t i = 0; i < a.loads.size(); ++i) {
    INFO("load " << i);
    CHECK(a.loads[i].kind == b.loads[i].kind);
    CHECK(a.loads[i].force == b.loads[i].force);
    CHECK(a.loads[i].moment == b.loads[i].moment);
    CHECK(a.loads[i].s_from == b.loads[i].s_from);
    CHECK(a.loads[i].s_to == b.loads[i].s_to);
    CHECK(a.loads[i].s == b.loads[i].s);
  }
  CHECK(a.mesh.elements == b.mesh.elements);
  CHECK(a.mesh.element == b.mesh.element);
  CHECK(a.mesh.auto_elements == b.mesh.auto_elements);
  CHECK(a.mesh.tolerance == b.mesh.tolerance);
  CHECK(a.mesh.grading == b.mesh.grading);
  CHECK(a.mesh.axial_points == b.mesh.axial_points);
  CHECK(a.mesh.radial_points == b.mesh.radial_points);
  CHECK(a.mesh.angular_points == b.mesh.angular_points);
  CHECK(a.solver.method == b.solver.method);
  CHECK(a.solver.max_iterations == b.solver.max_iterations);
  CHECK(a.solver.tolerance == b.solver.tolerance);
  CHECK(a.solver.max_load_steps == b.solver.max_load_steps);
  CHECK(a.transient.time_step == b.transient.time_step);
  CHECK(a.transient.end_time == b.transient.end_time);
  CHECK(a.transient.ramp_time == b.transient.ramp_time);
  CHECK(a.transient.spectral_radius == b.transient.spectral_radius);
  CHECK(a.transient.steady_tolerance == b.transient.steady_tolerance);
  CHECK(a.transient.average_revolutions == b.transient.average_revolutions);
}

// One rejected input: the TOML text (or an override) and the key the message must name.
struct BadInput {
  std::string text;
  std::string key;
};

void require_all_rejected(const std::vector<BadInput>& cases) {
  for (const auto& bad : cases) {
    const std::string message = error_of(bad.text);
    INFO("input:\n" << bad.text << "\nmessage: " << message);
    CHECK(message.rfind("bad.toml", 0) == 0);
    CHECK(message.find(" " + bad.key + ": ") != std::string::npos);
    CHECK(message.find("expected") != std::string::npos);
    CHECK(message.find('\n') == std::string::npos);
  }
}

}  // namespace

TEST_CASE("the example case of interfaces.md parses to the expected values", "[case_io]") {
  const Case c = parse_case(kExampleCase, "example.toml");
  CHECK(c.name == "osaka-250rpm");
  CHECK(c.source == "example.toml");
  CHECK(c.pipe.length == 3.155);
  CHECK(c.pipe.outer_diameter == 0.01905);
  CHECK(c.pipe.inner_diameter == 0.01588);
  CHECK(c.pipe.density == 2160.0);
  CHECK(c.pipe.flooded);
  CHECK(c.material.model == ancfit::MaterialModel::MooneyRivlin);
  CHECK(c.material.c10 == 4.4e7);
  CHECK(c.material.c01 == 1.0e7);
  CHECK(c.material.bulk_modulus == 1.6e9);
  const double mu = 2.0 * (4.4e7 + 1.0e7);
  CHECK(c.material.youngs_modulus == Approx(9.0 * 1.6e9 * mu / (3.0 * 1.6e9 + mu)));
  CHECK(c.material.poisson_ratio == Approx((3.0 * 1.6e9 - 2.0 * mu) / (2.0 * (3.0 * 1.6e9 + mu))));
  CHECK(c.material.locking_cure);
  CHECK(c.damping.ratio == 0.02);
  CHECK(c.damping.reference == ancfit::ReferenceFrequency::ClampedClamped);
  CHECK(c.damping.split == ancfit::DampingSplit::Uniform);
  CHECK(c.environment.gravity == 9.81);
  CHECK(c.environment.water_density == 1000.0);
  CHECK(c.environment.current_speed == 0.3);
  CHECK(c.environment.length_in_air == 0.26);
  CHECK(c.drive.rpm == 250.0);
  CHECK(c.drive.omega() == Approx(250.0 * 2.0 * std::numbers::pi / 60.0));
  CHECK(c.boundary.top == ancfit::EndCondition::Clamped);
  CHECK(c.boundary.bottom == ancfit::EndCondition::Guided);
  CHECK(c.bottom_reaction.nr_percent == 22.5);
  CHECK(c.bottom_reaction.basis == ancfit::WeightBasis::DryWeight);
  CHECK(c.hydro.model == ancfit::HydroModel::Crossflow);
  CHECK(c.hydro.fx_scale == 1.0);
  CHECK(c.hydro.fy_scale == 1.75);
  CHECK(c.hydro.fz_scale == 1.0);
  CHECK(c.hydro.added_mass_coefficient == 1.0);
  CHECK(c.hydro.drag == std::vector<std::array<double, 2>>{{0.0, 1.0}, {3.0, 1.0}});
  CHECK(c.hydro.lift == std::vector<std::array<double, 2>>{{0.0, 0.0}, {3.0, 3.0}});
  CHECK(c.hydro.tangential_drag == 0.0);
  CHECK(c.hydro.table.empty());
  REQUIRE(c.loads.size() == 2);
  CHECK(c.loads[0].kind == ancfit::LoadKind::Distributed);
  CHECK(c.loads[0].force == ancfit::Vec3{1.0, 0.0, 0.0});
  CHECK(c.loads[0].s_from == 0.0);
  CHECK(c.loads[0].s_to == 3.155);
  CHECK(c.loads[1].kind == ancfit::LoadKind::Point);
  CHECK(c.loads[1].s == 3.155);
  CHECK(c.loads[1].force == ancfit::Vec3{0.0, 0.0, 0.0});
  CHECK(c.loads[1].moment == ancfit::Vec3{0.0, 0.0, 0.0});
  CHECK(c.mesh.elements == 30);
  CHECK(c.solver.method == ancfit::SolverMethod::Steady);
}

TEST_CASE("every other key parses", "[case_io]") {
  const Case c = parse_case(R"(
[material]
model = "hookean"
youngs_modulus = 2
poisson_ratio = 0.25
locking_cure = false
[damping]
reference_frequency = 12.5
split = "htun2020"
[bottom_reaction]
basis = "submerged-weight"
[boundary]
top = "pinned"
bottom = "free"
[hydro]
model = "none"
table_reference_speed = 0.2
table_interpolation = "bilinear"
table_degree = 2
[mesh]
axial_points = 3
radial_points = 4
angular_points = 16
[solver]
method = "transient"
max_iterations = 7
tolerance = 1e-8
max_load_steps = 9
[transient]
time_step = 0.001
end_time = 5
ramp_time = 0
spectral_radius = 1
steady_tolerance = 1e-3
average_revolutions = 3
)",
                            "more.toml");
  CHECK(c.material.model == ancfit::MaterialModel::Hookean);
  CHECK(c.material.youngs_modulus == 2.0);  // an integer where a float is expected
  CHECK(c.material.poisson_ratio == 0.25);
  CHECK_FALSE(c.material.locking_cure);
  CHECK(c.damping.reference == ancfit::ReferenceFrequency::Given);
  CHECK(c.damping.reference_frequency == 12.5);
  CHECK(c.damping.split == ancfit::DampingSplit::Htun2020);
  CHECK(c.bottom_reaction.basis == ancfit::WeightBasis::SubmergedWeight);
  CHECK(c.boundary.top == ancfit::EndCondition::Pinned);
  CHECK(c.boundary.bottom == ancfit::EndCondition::Free);
  CHECK(c.hydro.model == ancfit::HydroModel::None);
  CHECK(c.hydro.table_reference_speed == 0.2);
  CHECK(c.hydro.table_interpolation == ancfit::TableInterpolation::Bilinear);
  CHECK(c.hydro.table_degree == 2);
  CHECK(c.mesh.axial_points == 3);
  CHECK(c.mesh.radial_points == 4);
  CHECK(c.mesh.angular_points == 16);
  CHECK(c.solver.method == ancfit::SolverMethod::Transient);
  CHECK(c.solver.max_iterations == 7);
  CHECK(c.solver.tolerance == 1e-8);
  CHECK(c.solver.max_load_steps == 9);
  CHECK(c.transient.time_step == 0.001);
  CHECK(c.transient.end_time == 5.0);
  CHECK(c.transient.ramp_time == 0.0);
  CHECK(c.transient.spectral_radius == 1.0);
  CHECK(c.transient.steady_tolerance == 1e-3);
  CHECK(c.transient.average_revolutions == 3);

  for (const auto& [name, reference] : {std::pair{"clamped-free", ancfit::ReferenceFrequency::ClampedFree},
                                        std::pair{"pinned-pinned", ancfit::ReferenceFrequency::PinnedPinned}}) {
    const Case d = parse_case(std::string("[damping]\nreference_frequency = \"") + name + "\"\n", "d.toml");
    CHECK(d.damping.reference == reference);
  }
  CHECK(parse_case("[boundary]\nbottom = \"clamped\"\n", "b.toml").boundary.bottom == ancfit::EndCondition::Clamped);
  CHECK(parse_case("[boundary]\nbottom = \"pinned\"\n", "b.toml").boundary.bottom == ancfit::EndCondition::Pinned);
}

TEST_CASE("a file with one key at its default gives the defaults of case.hpp; an empty one is refused", "[case_io]") {
  const Case parsed = parse_case("name = \"" + Case{}.name + "\"\n", "defaults.toml");
  require_same_case(parsed, Case{});
  CHECK(parsed.hydro.model == ancfit::HydroModel::None);
  CHECK(parsed.loads.empty());
  // Every key has a default, so an empty or comment-only file would be a pipe
  // in still water (with --set keys, below, the case is theirs).
  for (const std::string text : {"", "# a comment\n\n", "  \n\t\n"})
    CHECK_THROWS_WITH(parse_case(text, "empty.toml"),
                      "empty.toml: no keys (an empty or comment-only case file); set at least the keys that differ "
                      "from the defaults (docs/case-keys.md)");
}

TEST_CASE("hyperelastic constants from E and nu, or G and K, and back", "[case_io]") {
  const double youngs = 0.640e9, poisson = 0.46;
  const double mu = youngs / (2.0 * (1.0 + poisson));
  const double kappa = youngs / (3.0 * (1.0 - 2.0 * poisson));

  SECTION("neo-hookean from youngs_modulus and poisson_ratio") {
    const Case c =
        parse_case("[material]\nmodel = \"neo-hookean\"\nyoungs_modulus = 0.640e9\npoisson_ratio = 0.46\n", "nh.toml");
    CHECK(c.material.c10 == Approx(mu / 2.0).epsilon(1e-14));
    CHECK(c.material.c01 == 0.0);
    CHECK(c.material.bulk_modulus == Approx(kappa).epsilon(1e-14));
    CHECK(c.material.youngs_modulus == Approx(youngs).epsilon(1e-13));
    CHECK(c.material.poisson_ratio == Approx(poisson).epsilon(1e-13));
  }
  SECTION("mooney-rivlin from youngs_modulus, poisson_ratio and c01_fraction") {
    const Case c = parse_case(
        "[material]\nmodel = \"mooney-rivlin\"\nyoungs_modulus = 0.640e9\npoisson_ratio = 0.46\n"
        "c01_fraction = 0.25\n",
        "mr.toml");
    CHECK(c.material.c01 == Approx(0.25 * mu / 2.0).epsilon(1e-14));
    CHECK(c.material.c10 == Approx(0.75 * mu / 2.0).epsilon(1e-14));
    CHECK(c.material.c01 / (c.material.c10 + c.material.c01) == Approx(0.25));
    CHECK(c.material.bulk_modulus == Approx(kappa).epsilon(1e-14));
    CHECK(c.material.youngs_modulus == Approx(youngs).epsilon(1e-13));
    CHECK(c.material.poisson_ratio == Approx(poisson).epsilon(1e-13));
  }
  SECTION("mooney-rivlin from shear_modulus and bulk_modulus") {
    const Case c = parse_case(
        "[material]\nmodel = \"mooney-rivlin\"\nshear_modulus = 2e8\nbulk_modulus = 3e9\n"
        "c01_fraction = 0.5\n",
        "mr.toml");
    CHECK(c.material.c10 == Approx(5e7));
    CHECK(c.material.c01 == Approx(5e7));
    CHECK(c.material.bulk_modulus == 3e9);
    CHECK(c.material.youngs_modulus == Approx(9.0 * 3e9 * 2e8 / (3.0 * 3e9 + 2e8)));
    CHECK(c.material.poisson_ratio == Approx((9e9 - 4e8) / (2.0 * (9e9 + 2e8))));
  }
  SECTION("neo-hookean from c10 and bulk_modulus fills E and nu") {
    const Case c = parse_case("[material]\nmodel = \"neo-hookean\"\nc10 = 1e8\nbulk_modulus = 1e9\n", "nh.toml");
    CHECK(c.material.c01 == 0.0);
    CHECK(c.material.youngs_modulus == Approx(9.0 * 1e9 * 2e8 / (3e9 + 2e8)));
    CHECK(c.material.poisson_ratio == Approx((3e9 - 4e8) / (2.0 * (3e9 + 2e8))));
  }
  SECTION("hookean keeps E and nu and no hyperelastic constants") {
    const Case c = parse_case("[material]\nyoungs_modulus = 1e9\npoisson_ratio = 0.3\n", "h.toml");
    CHECK(c.material.model == ancfit::MaterialModel::Hookean);
    CHECK(c.material.youngs_modulus == 1e9);
    CHECK(c.material.poisson_ratio == 0.3);
    CHECK(c.material.c10 == 0.0);
    CHECK(c.material.bulk_modulus == 0.0);
  }
}

TEST_CASE("impossible values are errors naming the file and the key", "[case_io]") {
  const std::string mr = "[material]\nmodel = \"mooney-rivlin\"\n";
  const std::string nh = "[material]\nmodel = \"neo-hookean\"\n";
  require_all_rejected({
      {"name = \"\"", "name"},
      {"[pipe]\nlength = 0", "pipe.length"},
      {"[pipe]\nlength = -1", "pipe.length"},
      {"[pipe]\nlength = nan", "pipe.length"},
      {"[pipe]\nlength = inf", "pipe.length"},
      {"[pipe]\nouter_diameter = 0", "pipe.outer_diameter"},
      {"[pipe]\ninner_diameter = -0.001", "pipe.inner_diameter"},
      {"[pipe]\nouter_diameter = 0.02\ninner_diameter = 0.02", "pipe.inner_diameter"},
      {"[pipe]\ndensity = 0", "pipe.density"},
      {"[material]\nyoungs_modulus = 0", "material.youngs_modulus"},
      {"[material]\nyoungs_modulus = -inf", "material.youngs_modulus"},
      {"[material]\npoisson_ratio = 0.5", "material.poisson_ratio"},
      {"[material]\npoisson_ratio = -1", "material.poisson_ratio"},
      {mr + "c10 = -1\nc01 = 2\nbulk_modulus = 1e9", "material.c10"},
      {mr + "c10 = 1\nc01 = -1\nbulk_modulus = 1e9", "material.c01"},
      {nh + "c10 = 0\nbulk_modulus = 1e9", "material.c10"},
      {mr + "c10 = 1e7\nbulk_modulus = 0", "material.bulk_modulus"},
      {mr + "c10 = 1e7\nbulk_modulus = nan", "material.bulk_modulus"},
      {nh + "youngs_modulus = -1\npoisson_ratio = 0.3", "material.youngs_modulus"},
      {nh + "youngs_modulus = 1e9\npoisson_ratio = 0.5", "material.poisson_ratio"},
      {nh + "youngs_modulus = 1e9\npoisson_ratio = -1.5", "material.poisson_ratio"},
      {mr + "shear_modulus = 0\nbulk_modulus = 1e9", "material.shear_modulus"},
      {mr + "shear_modulus = 1e8\nbulk_modulus = -1", "material.bulk_modulus"},
      {mr + "youngs_modulus = 1e9\npoisson_ratio = 0.3\nc01_fraction = 1", "material.c01_fraction"},
      {mr + "youngs_modulus = 1e9\npoisson_ratio = 0.3\nc01_fraction = -0.1", "material.c01_fraction"},
      {"[damping]\nratio = 1", "damping.ratio"},
      {"[damping]\nratio = -0.01", "damping.ratio"},
      {"[damping]\nreference_frequency = 0", "damping.reference_frequency"},
      {"[damping]\nreference_frequency = -5.0", "damping.reference_frequency"},
      {"[damping]\nreference_frequency = \"clamped\"", "damping.reference_frequency"},
      {"[damping]\nreference_frequency = true", "damping.reference_frequency"},
      {"[damping]\nsplit = \"even\"", "damping.split"},
      {"[environment]\ngravity = nan", "environment.gravity"},
      {"[environment]\nwater_density = -1", "environment.water_density"},
      {"[environment]\ncurrent_speed = inf", "environment.current_speed"},
      {"[environment]\nlength_in_air = -0.1", "environment.length_in_air"},
      {"[environment]\nlength_in_air = inf", "environment.length_in_air"},
      {"[drive]\nrpm = inf", "drive.rpm"},
      {"[boundary]\ntop = \"guided\"", "boundary.top"},
      {"[boundary]\ntop = \"welded\"", "boundary.top"},
      {"[boundary]\nbottom = \"fixed\"", "boundary.bottom"},
      {"[boundary]\ntop = \"free\"\nbottom = \"free\"", "boundary.bottom"},
      {"[bottom_reaction]\nnr_percent = nan", "bottom_reaction.nr_percent"},
      {"[bottom_reaction]\nbasis = \"wet-weight\"", "bottom_reaction.basis"},
      {"[hydro]\nmodel = \"potential\"", "hydro.model"},
      {"[hydro]\nfx_scale = inf", "hydro.fx_scale"},
      {"[hydro]\nfy_scale = nan", "hydro.fy_scale"},
      {"[hydro]\nfz_scale = -inf", "hydro.fz_scale"},
      {"[hydro]\nadded_mass_coefficient = -1", "hydro.added_mass_coefficient"},
      {"[hydro]\ntangential_drag = -0.1", "hydro.tangential_drag"},
      {"[hydro]\ndrag = []", "hydro.drag"},
      {"[hydro]\ndrag = [[1.0, 1.0], [0.5, 1.0]]", "hydro.drag"},
      {"[hydro]\ndrag = [[-1.0, 1.0]]", "hydro.drag"},
      {"[hydro]\ndrag = [[0.0, nan]]", "hydro.drag"},
      {"[hydro]\ndrag = [[0.0, -1.0]]", "hydro.drag"},
      {"[hydro]\ndrag = [[0.0, 1.0, 2.0]]", "hydro.drag"},
      {"[hydro]\ndrag = 1.0", "hydro.drag"},
      {"[hydro]\nlift = [[0.0, 0.0], [0.0, 1.0]]", "hydro.lift"},
      {"[hydro]\nlift = [[inf, 0.0]]", "hydro.lift"},
      {"[hydro]\nmodel = \"table\"", "hydro.table"},
      {"[hydro]\nmodel = \"table\"\ntable = \"no-such-forces.csv\"", "hydro.table"},
      {"[hydro]\ntable_interpolation = \"cubic\"", "hydro.table_interpolation"},
      {"[hydro]\ntable_degree = 0", "hydro.table_degree"},
      {"[hydro]\ntable_degree = 7", "hydro.table_degree"},
      {"[hydro]\ntable_reference_speed = 0", "hydro.table_reference_speed"},
      {"[[load]]\nkind = \"distributed\"\ns_from = -0.1\ns_to = 1", "load.0.s_from"},
      {"[[load]]\nkind = \"distributed\"\ns_from = 1\ns_to = 1", "load.0.s_to"},
      {"[pipe]\nlength = 2\n[[load]]\nkind = \"distributed\"\ns_to = 2.5", "load.0.s_to"},
      {"[[load]]\nkind = \"distributed\"\ns_to = 1\nforce = [1, nan, 0]", "load.0.force"},
      {"[[load]]\nkind = \"distributed\"\ns_to = 1\nforce = [1, 0]", "load.0.force"},
      {"[[load]]\nkind = \"distributed\"\ns_to = 1\nforce = [1, \"0\", 0]", "load.0.force"},
      {"[[load]]\nkind = \"distributed\"", "load.0.s_to"},
      {"[[load]]\nkind = \"distributed\"\ns_to = 1\nmoment = [0, 0, 0]", "load.0.moment"},
      {"[[load]]\nkind = \"distributed\"\ns_to = 1\ns = 0.5", "load.0.s"},
      {"[[load]]\nkind = \"point\"\ns = -0.5", "load.0.s"},
      {"[pipe]\nlength = 2\n[[load]]\nkind = \"point\"\ns = 2.5", "load.0.s"},
      {"[[load]]\nkind = \"point\"", "load.0.s"},
      {"[[load]]\nkind = \"point\"\ns = 1\nmoment = [0, inf, 0]", "load.0.moment"},
      {"[[load]]\nkind = \"point\"\ns = 1\ns_to = 2", "load.0.s_to"},
      {"[[load]]\nkind = \"point\"\ns = 1\n[[load]]\nkind = \"torque\"", "load.1.kind"},
      {"[[load]]\ns = 1", "load.0.kind"},
      {"[load]\nkind = \"point\"\ns = 1", "load"},
      {"load = [1, 2]", "load.0"},
      {"[mesh]\nelements = 0", "mesh.elements"},
      {"[mesh]\nelements = 100001", "mesh.elements"},
      {"[mesh]\nelements = \"many\"", "mesh.elements"},
      {"[mesh]\nelement = \"cubic\"", "mesh.element"},
      {"[mesh]\ngrading = 0.5", "mesh.grading"},
      {"[mesh]\ntolerance = -1", "mesh.tolerance"},
      {"[mesh]\nelements = 99999999999", "mesh.elements"},
      {"[mesh]\naxial_points = 1", "mesh.axial_points"},
      {"[mesh]\naxial_points = 2", "mesh.axial_points"},  // the elastic line needs 3
      {"[mesh]\naxial_points = 11", "mesh.axial_points"},
      {"[mesh]\nradial_points = 0", "mesh.radial_points"},
      {"[mesh]\nradial_points = 11", "mesh.radial_points"},
      {"[mesh]\nangular_points = 7", "mesh.angular_points"},
      {"[mesh]\nangular_points = 65", "mesh.angular_points"},
      {"[solver]\nmethod = \"implicit\"", "solver.method"},
      {"[solver]\nmax_iterations = 0", "solver.max_iterations"},
      {"[solver]\ntolerance = 0", "solver.tolerance"},
      {"[solver]\nmax_load_steps = 0", "solver.max_load_steps"},
      {"[transient]\ntime_step = 0", "transient.time_step"},
      {"[transient]\nend_time = -1", "transient.end_time"},
      {"[transient]\nramp_time = -1", "transient.ramp_time"},
      {"[transient]\nspectral_radius = 1.1", "transient.spectral_radius"},
      {"[transient]\nspectral_radius = -0.1", "transient.spectral_radius"},
      {"[transient]\nsteady_tolerance = 0", "transient.steady_tolerance"},
      {"[transient]\naverage_revolutions = 0", "transient.average_revolutions"},
  });
}

TEST_CASE("material parameter sets must match the law", "[case_io]") {
  const std::string mr = "[material]\nmodel = \"mooney-rivlin\"\n";
  const std::string nh = "[material]\nmodel = \"neo-hookean\"\n";
  require_all_rejected({
      // Hookean takes E and nu only.
      {"[material]\nmodel = \"hookean\"\nc10 = 1e7", "material.c10"},
      {"[material]\nc01 = 1e7", "material.c01"},
      {"[material]\nbulk_modulus = 1e9", "material.bulk_modulus"},
      {"[material]\nshear_modulus = 1e8", "material.shear_modulus"},
      {"[material]\nc01_fraction = 0.1", "material.c01_fraction"},
      // c01 and c01_fraction are Mooney-Rivlin only.
      {nh + "c10 = 1e7\nc01 = 1e6\nbulk_modulus = 1e9", "material.c01"},
      {nh + "youngs_modulus = 1e9\npoisson_ratio = 0.3\nc01_fraction = 0.1", "material.c01_fraction"},
      // Exactly one complete set.
      {nh, "material"},
      {nh + "c10 = 1e7\nbulk_modulus = 1e9\nyoungs_modulus = 1e9", "material.youngs_modulus"},
      {mr + "c10 = 1e7\nshear_modulus = 1e8\nbulk_modulus = 1e9", "material.shear_modulus"},
      {nh + "c10 = 1e7", "material.bulk_modulus"},
      {mr + "c01 = 1e7\nbulk_modulus = 1e9", "material.c10"},
      {nh + "youngs_modulus = 1e9", "material.poisson_ratio"},
      {nh + "poisson_ratio = 0.3", "material.youngs_modulus"},
      {nh + "youngs_modulus = 1e9\npoisson_ratio = 0.3\nbulk_modulus = 1e9", "material.bulk_modulus"},
      {mr + "shear_modulus = 1e8", "material.bulk_modulus"},
      {mr + "c10 = 1e7\nbulk_modulus = 1e9\nc01_fraction = 0.1", "material.c01_fraction"},
      {"[material]\nmodel = \"ogden\"", "material.model"},
  });
}

TEST_CASE("wrong types are errors naming the key and the type", "[case_io]") {
  require_all_rejected({
      {"name = 3", "name"},
      {"pipe = 3", "pipe"},
      {"[pipe]\nlength = \"3.155\"", "pipe.length"},
      {"[pipe]\nflooded = 1", "pipe.flooded"},
      {"[material]\nmodel = 1", "material.model"},
      {"[mesh]\nelements = 30.0", "mesh.elements"},
      {"[mesh]\nelements = \"30\"", "mesh.elements"},
      {"[hydro]\ntable = 3", "hydro.table"},
      {"[drive]\nrpm = 1979-05-27", "drive.rpm"},
  });
  CHECK_THAT(error_of("[pipe]\nlength = \"3.155\""), Catch::Contains("expected a number, got the string \"3.155\""));
  CHECK_THAT(error_of("[mesh]\nelements = 30.5"), Catch::Contains("expected an integer, got 30.5"));
}

TEST_CASE("messages have the form file:line: key: expected ..., got ...", "[case_io]") {
  CHECK(error_of("[pipe]\nlength = -1\n") == "bad.toml:2: pipe.length: expected a number > 0, got -1");
  // A key the file does not give has no line.
  CHECK(error_of("[pipe]\nouter_diameter = 0.01\n") ==
        "bad.toml: pipe.inner_diameter: expected a number >= 0 and < outer_diameter = 0.01, "
        "got 0.01588");
}

TEST_CASE("read_case puts the file name and the line in messages", "[case_io]") {
  const ancfit::test::TempDir dir;
  const auto file = dir.write("line.toml", "name = \"x\"\n\n[pipe]\ndensity = 2000\nlength = -3\n");
  try {
    ancfit::read_case(file);
    FAIL("no InputError");
  } catch (const InputError& error) {
    CHECK(std::string(error.what()) == file.string() + ":5: pipe.length: expected a number > 0, got -3");
  }
  CHECK_THROWS_WITH(ancfit::read_case(dir.path() / "missing.toml"),
                    (dir.path() / "missing.toml").string() + ": cannot open");
  CHECK_THROWS_WITH(ancfit::read_case(dir.path()), dir.path().string() + ": cannot open");
}

TEST_CASE("TOML syntax errors give file, line and column", "[case_io]") {
  const std::string message = error_of("name = \"x\"\n[pipe]\nlength = = 3\n");
  CHECK_THAT(message, Catch::StartsWith("bad.toml:3:"));
  CHECK(message.find('\n') == std::string::npos);
  CHECK_THAT(error_of("[pipe]\n[pipe]\n"), Catch::StartsWith("bad.toml:2:"));
}

TEST_CASE("unknown keys are errors with the closest known key", "[case_io]") {
  CHECK(error_of("[pipe]\nlength = 3\nlenght = 3\n") ==
        "bad.toml:3: pipe.lenght: unknown key (did you mean pipe.length?)");
  CHECK(error_of("[hydro]\nfy_scal = 1.0\n") ==
        "bad.toml:2: hydro.fy_scal: unknown key (did you mean hydro.fy_scale?)");
  CHECK(error_of("[pipes]\nlength = 3\n") == "bad.toml:1: pipes: unknown key (did you mean pipe?)");
  CHECK(error_of("colour = \"red\"\n") == "bad.toml:1: colour: unknown key");
  CHECK(error_of("[[load]]\nkind = \"point\"\ns = 1\nforse = [0, 0, 0]\n") ==
        "bad.toml:4: load.0.forse: unknown key (did you mean load.0.force?)");
}

TEST_CASE("set overrides (--set) apply to any key before validation", "[case_io]") {
  SECTION("numbers, strings and bare words") {
    const Case c = parse_case(kExampleCase, "ex.toml",
                              {"drive.rpm=300", "hydro.fy_scale=1.5", "name=\"renamed\"", "boundary.bottom=free",
                               "mesh.elements=8", "damping.reference_frequency=pinned-pinned"});
    CHECK(c.drive.rpm == 300.0);
    CHECK(c.hydro.fy_scale == 1.5);
    CHECK(c.name == "renamed");
    CHECK(c.boundary.bottom == ancfit::EndCondition::Free);
    CHECK(c.mesh.elements == 8);
    CHECK(c.damping.reference == ancfit::ReferenceFrequency::PinnedPinned);
  }
  SECTION("arrays and a number where the file had a string") {
    const Case c =
        parse_case(kExampleCase, "ex.toml",
                   {"hydro.drag=[[0, 1.2], [2, 1.5]]", "damping.reference_frequency=40", "load.1.force=[0, 2, 0]"});
    CHECK(c.hydro.drag == std::vector<std::array<double, 2>>{{0.0, 1.2}, {2.0, 1.5}});
    CHECK(c.damping.reference == ancfit::ReferenceFrequency::Given);
    CHECK(c.damping.reference_frequency == 40.0);
    CHECK(c.loads[1].force == ancfit::Vec3{0.0, 2.0, 0.0});
  }
  SECTION("creating tables, keys and a load") {
    const Case c =
        parse_case("name = \"base\"\n", "base.toml",
                   {"transient.time_step=0.001", "load.0.kind=point", "load.0.s=1.5", "load.0.force=[1, 0, 0]",
                    "material.model=neo-hookean", "material.c10=1e7", "material.bulk_modulus=1e9"});
    CHECK(c.transient.time_step == 0.001);
    REQUIRE(c.loads.size() == 1);
    CHECK(c.loads[0].kind == ancfit::LoadKind::Point);
    CHECK(c.loads[0].s == 1.5);
    CHECK(c.loads[0].force == ancfit::Vec3{1.0, 0.0, 0.0});
    CHECK(c.material.model == ancfit::MaterialModel::NeoHookean);
    CHECK(c.material.c10 == 1e7);
  }
  SECTION("later overrides win") { CHECK(parse_case("", "e.toml", {"drive.rpm=1", "drive.rpm=2"}).drive.rpm == 2.0); }
  SECTION("unknown keys are errors naming them") {
    CHECK(error_of("", {"pipe.lenght=3"}) == "bad.toml: --set pipe.lenght: unknown key (did you mean pipe.length?)");
    CHECK_THAT(error_of("", {"colour=red"}), Catch::Contains("--set colour: unknown key"));
    CHECK_THAT(error_of("", {"pipe=3"}), Catch::Contains("--set pipe: unknown key"));
    CHECK_THAT(error_of("", {"load.x.s=3"}), Catch::Contains("--set load.x.s: unknown key"));
    CHECK_THAT(error_of("", {"load.0.forse=[0,0,0]"}),
               Catch::Contains("--set load.0.forse: unknown key (did you mean load.0.force?)"));
    CHECK_THAT(error_of("", {"drive.rpm"}), Catch::Contains("--set drive.rpm: expected KEY=VALUE"));
  }
  SECTION("bad values name --set and the key, without a line") {
    CHECK(error_of(kExampleCase, {"pipe.length=-2"}) == "bad.toml: --set pipe.length: expected a number > 0, got -2");
    CHECK(error_of(kExampleCase, {"pipe.length=abc"}) ==
          "bad.toml: --set pipe.length: expected a number, got the string \"abc\"");
    CHECK_THAT(error_of(kExampleCase, {"load.5.s=1"}), Catch::Contains("--set load.5.s: expected a load index <= 2"));
    CHECK_THAT(error_of("pipe = 3", {"pipe.length=1"}), Catch::Contains("bad.toml:1: pipe"));
  }
}

TEST_CASE("hydro.table is relative to the case file", "[case_io]") {
  const ancfit::test::TempDir dir;
  const auto table = dir.write("tables/forces.csv", "rpm,tilt_deg,oblique_deg,fx,fy,fz\n");
  const auto file = dir.write("cases/tank.toml", "[hydro]\nmodel = \"table\"\ntable = \"../tables/forces.csv\"\n");
  const Case c = ancfit::read_case(file);
  CHECK(c.hydro.table.is_absolute());
  CHECK(std::filesystem::equivalent(c.hydro.table, table));
  CHECK(c.hydro.table == std::filesystem::absolute(table).lexically_normal());

  // The same key given by --set is relative to the case file too.
  const auto sibling = dir.write("cases/local.csv", "");
  const Case d = ancfit::read_case(file, {"hydro.table=local.csv"});
  CHECK(d.hydro.table == std::filesystem::absolute(sibling).lexically_normal());

  // A table that does not exist is an error only when it is used.
  const auto unused = dir.write("cases/unused.toml", "[hydro]\ntable = \"none.csv\"\n");
  CHECK_NOTHROW(ancfit::read_case(unused));
  CHECK_THROWS_WITH(ancfit::read_case(unused, {"hydro.model=table"}),
                    Catch::Contains("hydro.table: expected an existing file"));
}

TEST_CASE("validate() checks a case built in code", "[case_io]") {
  Case c;
  CHECK_NOTHROW(ancfit::validate(c, "built"));
  c.pipe.length = -1.0;
  CHECK_THROWS_WITH(ancfit::validate(c, "built"), "built: pipe.length: expected a number > 0, got -1");
  c = Case{};
  c.material.model = ancfit::MaterialModel::NeoHookean;  // c10 = 0, bulk_modulus = 0
  CHECK_THROWS_AS(ancfit::validate(c, "built"), InputError);
  c.material.c10 = 1e7;
  c.material.bulk_modulus = 1e9;
  CHECK_NOTHROW(ancfit::validate(c, "built"));
  c.material.c01 = 1e6;
  CHECK_THROWS_WITH(ancfit::validate(c, "built"), Catch::Contains("built: material.c01"));
}

TEST_CASE("case_to_toml writes a file that reads back to the same case", "[case_io]") {
  const ancfit::test::TempDir dir;
  const auto table = dir.write("forces.csv", "rpm,tilt_deg,oblique_deg,fx,fy,fz\n");

  std::vector<Case> cases;
  cases.push_back(parse_case(kExampleCase, dir.path() / "example.toml"));
  cases.push_back(Case{});
  cases.push_back(
      parse_case("name = \"odd \\\"name\\\" \\\\ \\t\"\n"
                 "[material]\nmodel = \"neo-hookean\"\nyoungs_modulus = 0.64e9\npoisson_ratio = 0.46\n"
                 "locking_cure = false\n"
                 "[damping]\nratio = 0.1\nreference_frequency = 12.345678901234567\nsplit = \"htun2020\"\n"
                 "[environment]\ngravity = 1e-300\ncurrent_speed = 0.1\n"
                 "[drive]\nrpm = -123.456\n"
                 "[boundary]\ntop = \"free\"\nbottom = \"clamped\"\n"
                 "[bottom_reaction]\nnr_percent = -5.5\nbasis = \"submerged-weight\"\n"
                 "[hydro]\nmodel = \"table\"\ntable = \"forces.csv\"\ntable_interpolation = \"bilinear\"\n"
                 "table_degree = 5\ntable_reference_speed = 0.7\ntangential_drag = 0.01\n"
                 "lift = [[0.1, -0.3]]\n"
                 "[[load]]\nkind = \"point\"\ns = 0.1\nforce = [0.1, 0.2, 0.3]\nmoment = [1e-9, 2, 3]\n"
                 "[[load]]\nkind = \"distributed\"\ns_from = 1\ns_to = 2\nforce = [3, 2, 1]\n"
                 "[mesh]\nelements = 7\nelement = \"continuum\"\ngrading = 2.5\naxial_points = 4\n"
                 "radial_points = 3\nangular_points = 12\n"
                 "[solver]\nmethod = \"transient\"\nmax_iterations = 5\ntolerance = 3e-7\n"
                 "max_load_steps = 2\n"
                 "[transient]\ntime_step = 1e-4\nend_time = 3\nramp_time = 0.5\nspectral_radius = 0\n"
                 "steady_tolerance = 1e-5\naverage_revolutions = 4\n",
                 dir.path() / "odd.toml"));
  cases.push_back(
      parse_case("[material]\nmodel = \"mooney-rivlin\"\nyoungs_modulus = 0.64e9\npoisson_ratio = 0.4999\n"
                 "c01_fraction = 0.3\n[damping]\nreference_frequency = \"clamped-free\"\n",
                 dir.path() / "mr.toml"));
  cases.push_back(parse_case("[mesh]\nelements = \"auto\"\ntolerance = 0.001\n", dir.path() / "auto.toml"));
  REQUIRE(cases.back().mesh.auto_elements);
  for (const Case& original : cases) {
    const std::string text = ancfit::case_to_toml(original);
    INFO(text);
    const Case copy = parse_case(text, dir.path() / "copy.toml");
    require_same_case(copy, original);
    CHECK(ancfit::case_to_toml(copy) == text);
  }
}

TEST_CASE("case_keys lists every accepted key", "[case_io]") {
  const auto keys = ancfit::case_keys();
  CHECK(keys.front() == "name");
  CHECK(std::find(keys.begin(), keys.end(), "hydro.fy_scale") != keys.end());
  CHECK(std::find(keys.begin(), keys.end(), "load.<index>.force") != keys.end());
  CHECK(std::find(keys.begin(), keys.end(), "transient.average_revolutions") != keys.end());
}

TEST_CASE("validate() of a case built in code does not look at its files", "[case_io]") {
  // A fit validates the case of every evaluation; the model already has the
  // force table, so a table file moved away mid-fit must not matter.
  Case c;
  c.hydro.model = ancfit::HydroModel::Table;
  c.hydro.table = "/nonexistent/forces.csv";
  CHECK_NOTHROW(ancfit::validate(c, "built"));
  c.hydro.table.clear();
  CHECK_THROWS_WITH(ancfit::validate(c, "built"), Catch::Contains("hydro.table: expected a force table file"));
}
