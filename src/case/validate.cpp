// Range and consistency checks of a case: each key's bound from the schema,
// then the rules that relate keys to each other.
#include <cmath>
#include <filesystem>

#include "ancfit/case/case_io.hpp"
#include "ancfit/general/format.hpp"
#include "messages.hpp"

namespace ancfit {
namespace case_detail {
namespace {

namespace fs = std::filesystem;

void check_bounds(const Checker& check, const Case& c) {
  for (const CaseKey& key : case_schema()) {
    if (key.handling == KeyHandling::ByHand || key.bound.kind == KeyBound::Kind::None || !key.applies_to(c)) continue;
    const KeyValue value = key.get(c);
    if (const auto* number = std::get_if<double>(&value))
      check.bound(key.bound, *number, false, key.dotted());
    else if (const auto* integer = std::get_if<int>(&value))
      check.bound(key.bound, *integer, true, key.dotted());
  }
}

void check_coefficient_table(const Checker& check, const std::vector<std::array<double, 2>>& pairs,
                             const std::string& key, bool coefficient_non_negative) {
  check.require(!pairs.empty(), key, "at least one [a, C] pair", "an empty array");
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto [a, coefficient] = pairs[i];
    const std::string which = "pair " + std::to_string(i + 1);
    check.require(std::isfinite(a) && a >= 0, key, "spin ratios a >= 0", "a = " + format_number(a) + " in " + which);
    check.require(std::isfinite(coefficient), key, "finite coefficients", format_number(coefficient) + " in " + which);
    if (coefficient_non_negative)
      check.require(coefficient >= 0, key, "drag coefficients >= 0", format_number(coefficient) + " in " + which);
    if (i > 0)
      check.require(a > pairs[i - 1][0], key, "strictly increasing spin ratios",
                    "a = " + format_number(a) + " after a = " + format_number(pairs[i - 1][0]) + " in " + which);
  }
}

void check_vec3(const Checker& check, const Vec3& v, const std::string& key) {
  for (double component : v)
    check.require(std::isfinite(component), key, "3 finite numbers", "a component " + format_number(component));
}

void check_material(const Checker& check, const MaterialSpec& material) {
  if (material.model == MaterialModel::Hookean) return;
  if (material.model == MaterialModel::NeoHookean)
    check.require(material.c01 == 0, "material.c01", "0 for model \"neo-hookean\"", format_number(material.c01));
  check.require(material.c10 + material.c01 > 0, "material.c01", "c10 + c01 > 0 (the shear modulus is 2 (c10 + c01))",
                "c10 + c01 = " + format_number(material.c10 + material.c01));
}

void check_loads(const Checker& check, const Case& c) {
  const double length = c.pipe.length;
  for (std::size_t i = 0; i < c.loads.size(); ++i) {
    const auto& load = c.loads[i];
    const std::string prefix = "load." + std::to_string(i) + ".";
    check_vec3(check, load.force, prefix + "force");
    if (load.kind == LoadKind::Distributed) {
      check.require(std::isfinite(load.s_from) && load.s_from >= 0 && load.s_from < length, prefix + "s_from",
                    "a number >= 0 and < pipe.length = " + format_number(length), format_number(load.s_from));
      check.require(
          std::isfinite(load.s_to) && load.s_to > load.s_from && load.s_to <= length, prefix + "s_to",
          "a number > s_from = " + format_number(load.s_from) + " and <= pipe.length = " + format_number(length),
          format_number(load.s_to));
    } else {
      check_vec3(check, load.moment, prefix + "moment");
      check.bound({KeyBound::Kind::Closed, 0.0, length}, load.s, false, prefix + "s");
    }
  }
}

void check_hydro(const Checker& check, const HydroSpec& hydro, bool check_files) {
  check_coefficient_table(check, hydro.drag, "hydro.drag", true);
  check_coefficient_table(check, hydro.lift, "hydro.lift", false);
  if (hydro.model != HydroModel::Table) return;
  check.require(!hydro.table.empty(), "hydro.table", "a force table file (required for model \"table\")", "nothing");
  if (!check_files) return;
  std::error_code error;
  check.require(fs::is_regular_file(hydro.table, error), "hydro.table", "an existing file",
                in_quotes(hydro.table.string()));
}

void check_mesh_and_solver(const Checker& check, const Case& c) {
  const auto& mesh = c.mesh;
  check.bound(find_case_key("mesh", "elements")->bound, mesh.elements, true, "mesh.elements");
  // The elastic line's axial strain is quadratic along the element: 2 points
  // would leave one of its modes without energy.
  check.integer_in(mesh.axial_points, mesh.element == ElementFormulation::ElasticLine ? 3 : 2, 10, "mesh.axial_points");
  // Each trial mesh of "auto" is a full solve: steady only.
  check.require(!mesh.auto_elements || c.solver.method == SolverMethod::Steady, "mesh.elements",
                "an integer with solver.method = \"transient\" (\"auto\" needs the steady solver)", "\"auto\"");
}

}  // namespace

void validate_case(const Case& c, const OriginOf& origin_of, bool check_files) {
  const Checker check(origin_of);
  check.require(!c.name.empty(), "name", "a non-empty string", "an empty string");
  check_bounds(check, c);

  const auto& pipe = c.pipe;
  check.require(
      std::isfinite(pipe.inner_diameter) && pipe.inner_diameter >= 0 && pipe.inner_diameter < pipe.outer_diameter,
      "pipe.inner_diameter", "a number >= 0 and < outer_diameter = " + format_number(pipe.outer_diameter),
      format_number(pipe.inner_diameter));
  check_material(check, c.material);
  if (c.damping.reference == ReferenceFrequency::Given)
    check.bound(find_case_key("damping", "reference_frequency")->bound, c.damping.reference_frequency, false,
                "damping.reference_frequency");
  check.require(c.environment.water_density > 0 || c.hydro.model == HydroModel::None, "environment.water_density",
                "a number > 0 with hydro.model = \"" + choice_name("hydro", "model", static_cast<int>(c.hydro.model)) +
                    "\" (0 is a beam in vacuum: hydro.model = \"none\")",
                "0");
  check.require(c.boundary.top != EndCondition::Guided, "boundary.top",
                "\"clamped\", \"pinned\" or \"free\" (the guide is at the bottom)", "\"guided\"");
  check.require(!(c.boundary.top == EndCondition::Free && c.boundary.bottom == EndCondition::Free), "boundary.bottom",
                "a supported end when the top is free (a free-free pipe floats)", "\"free\"");
  check_hydro(check, c.hydro, check_files);
  check_loads(check, c);
  check_mesh_and_solver(check, c);
}

}  // namespace case_detail

void validate(const Case& c, const std::string& where) {
  // The files were checked when the case was read; a fit validates every
  // evaluation's case and must not touch them again (the model has the table).
  case_detail::validate_case(
      c, [&](const std::string& key) { return where + ": " + key; }, false);
}

}  // namespace ancfit
