// Case files: TOML -> overrides -> typed reading -> validation.
//
// Reading is in three passes so that each message can name where a value
// came from: `--set` overrides are applied to the parsed TOML tree
// (remembering which keys they touched), the tree is read into a Case with
// type checks, then validate_case() checks every value, asking `Origins` for
// the "file:line: key" of the key it complains about.  Writing a case back
// (case_to_toml) is in case_writer.cpp.
#include "ancfit/case/case_io.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <string_view>
#include <utility>

#include "ancfit/general/errors.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;
using namespace std::string_view_literals;

// ---------------------------------------------------------------- schema --

constexpr std::array kTopLevelKeys = {
    "name"sv,        "pipe"sv,  "material"sv,        "damping"sv, "environment"sv,
    "drive"sv,       "boundary"sv, "bottom_reaction"sv, "hydro"sv, "load"sv,
    "mesh"sv,        "solver"sv, "transient"sv};
constexpr std::array kPipeKeys = {"length"sv, "outer_diameter"sv, "inner_diameter"sv,
                                  "density"sv, "flooded"sv};
constexpr std::array kMaterialKeys = {"model"sv,        "youngs_modulus"sv, "poisson_ratio"sv,
                                      "c10"sv,          "c01"sv,            "bulk_modulus"sv,
                                      "shear_modulus"sv, "c01_fraction"sv,  "locking_cure"sv};
constexpr std::array kDampingKeys = {"ratio"sv, "reference_frequency"sv, "split"sv};
constexpr std::array kEnvironmentKeys = {"gravity"sv, "water_density"sv, "current_speed"sv,
                                         "length_in_air"sv};
constexpr std::array kDriveKeys = {"rpm"sv};
constexpr std::array kBoundaryKeys = {"top"sv, "bottom"sv};
constexpr std::array kBottomReactionKeys = {"nr_percent"sv, "basis"sv};
constexpr std::array kHydroKeys = {
    "model"sv,          "fx_scale"sv,           "fy_scale"sv,        "fz_scale"sv,
    "added_mass_coefficient"sv, "drag"sv,       "lift"sv,            "tangential_drag"sv,
    "table"sv,          "table_reference_speed"sv, "table_interpolation"sv, "table_degree"sv};
constexpr std::array kLoadKeys = {"kind"sv, "force"sv, "moment"sv, "s_from"sv, "s_to"sv, "s"sv};
constexpr std::array kMeshKeys = {"elements"sv, "element"sv, "tolerance"sv, "grading"sv, "axial_points"sv, "radial_points"sv,
                                  "angular_points"sv};
constexpr std::array kSolverKeys = {"method"sv, "max_iterations"sv, "tolerance"sv,
                                    "max_load_steps"sv};
constexpr std::array kTransientKeys = {"time_step"sv,       "end_time"sv,
                                       "ramp_time"sv,       "spectral_radius"sv,
                                       "steady_tolerance"sv, "average_revolutions"sv};

// Keys of a table given by its top-level name; empty for unknown names and
// for "name" (a value, not a table).
std::span<const std::string_view> keys_of_table(std::string_view table) {
  if (table == "pipe") return kPipeKeys;
  if (table == "material") return kMaterialKeys;
  if (table == "damping") return kDampingKeys;
  if (table == "environment") return kEnvironmentKeys;
  if (table == "drive") return kDriveKeys;
  if (table == "boundary") return kBoundaryKeys;
  if (table == "bottom_reaction") return kBottomReactionKeys;
  if (table == "hydro") return kHydroKeys;
  if (table == "load") return kLoadKeys;
  if (table == "mesh") return kMeshKeys;
  if (table == "solver") return kSolverKeys;
  if (table == "transient") return kTransientKeys;
  return {};
}

bool contains(std::span<const std::string_view> keys, std::string_view key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

// Optimal string alignment distance: Levenshtein plus adjacent transpositions,
// so that "lenght" is one edit from "length".
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

// " (did you mean X?)" for the closest candidate within two edits, else "".
std::string suggestion(std::string_view wrong, const std::vector<std::string>& candidates) {
  const std::string* best = nullptr;
  std::size_t best_distance = 3;
  for (const auto& candidate : candidates) {
    const std::size_t distance = edit_distance(wrong, candidate);
    if (distance < best_distance) {
      best_distance = distance;
      best = &candidate;
    }
  }
  return best ? " (did you mean " + *best + "?)" : "";
}

std::vector<std::string> split_dotted(std::string_view dotted) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = dotted.find('.', start);
    parts.emplace_back(dotted.substr(start, dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return parts;
}

std::optional<std::size_t> parse_index(std::string_view text) {
  std::size_t index = 0;
  if (text.empty() || text.size() > 9) return std::nullopt;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), index);
  if (error != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return index;
}

// The dotted key of an override if it names a known case key ("load.01.s"
// comes back as "load.1.s"), else nothing.
std::optional<std::string> canonical_case_key(std::string_view dotted) {
  const auto parts = split_dotted(dotted);
  if (parts.size() == 1 && parts[0] == "name") return parts[0];
  if (parts.size() == 2 && parts[0] != "load" && contains(keys_of_table(parts[0]), parts[1]))
    return parts[0] + "." + parts[1];
  if (parts.size() == 3 && parts[0] == "load" && contains(kLoadKeys, parts[2])) {
    if (const auto index = parse_index(parts[1]))
      return "load." + std::to_string(*index) + "." + parts[2];
  }
  return std::nullopt;
}

// ------------------------------------------------------- describing values --

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string in_quotes(std::string_view text) {
  constexpr std::size_t kMaxShown = 60;
  std::string shown(text.substr(0, kMaxShown));
  if (text.size() > kMaxShown) shown += "...";
  return "\"" + shown + "\"";
}

// What a TOML value is, for the "got ..." half of a message.
std::string describe(const toml::node& node) {
  if (const auto* s = node.as_string()) return "the string " + in_quotes(s->get());
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return format_number(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = node.as_array())
    return a->empty() ? "an empty array"
                      : "an array of " + std::to_string(a->size()) +
                            (a->size() == 1 ? " element" : " elements");
  if (node.is_table()) return "a table";
  return "a date or time";
}

// ---------------------------------------------------------------- origins --

const toml::node* find_node(const toml::table& root, std::string_view dotted) {
  const toml::node* node = &root;
  for (const auto& part : split_dotted(dotted)) {
    if (const auto* table = node->as_table()) {
      node = table->get(part);
    } else if (const auto* array = node->as_array()) {
      const auto index = parse_index(part);
      node = index && *index < array->size() ? array->get(*index) : nullptr;
    } else {
      node = nullptr;
    }
    if (!node) return nullptr;
  }
  return node;
}

// Where the value of a dotted key came from, as the prefix of a message:
// "case.toml:12: pipe.length", "case.toml: --set pipe.length" or, for a key
// the file does not give, "case.toml: pipe.length".
class Origins {
 public:
  Origins(std::string file, const toml::table* root, std::set<std::string> overridden)
      : file_(std::move(file)), root_(root), overridden_(std::move(overridden)) {}

  const std::string& file() const { return file_; }

  std::string of(const std::string& key) const {
    for (std::string prefix = key;;) {
      if (overridden_.count(prefix)) return file_ + ": --set " + key;
      const auto dot = prefix.rfind('.');
      if (dot == std::string::npos) break;
      prefix.resize(dot);
    }
    const toml::node* node = root_ ? find_node(*root_, key) : nullptr;
    return of(key, node);
  }

  // When the node is at hand (its copy may live outside the root).
  std::string of(const std::string& key, const toml::node* node) const {
    if (overridden_.count(key)) return file_ + ": --set " + key;
    if (node && node->source().begin.line > 0)
      return file_ + ":" + std::to_string(node->source().begin.line) + ": " + key;
    return file_ + ": " + key;
  }

 private:
  std::string file_;
  const toml::table* root_;
  std::set<std::string> overridden_;
};

[[noreturn]] void fail(const std::string& origin, std::string_view expected,
                       std::string_view got) {
  throw InputError(origin + ": expected " + std::string(expected) + ", got " + std::string(got));
}

// ------------------------------------------------------------- validation --

using OriginOf = std::function<std::string(const std::string& key)>;

// One rule per call: `ok` or an InputError "<origin of key>: expected ..., got ...".
class Checker {
 public:
  explicit Checker(OriginOf origin_of) : origin_of_(std::move(origin_of)) {}

  void require(bool ok, const std::string& key, std::string_view expected,
               std::string_view got) const {
    if (!ok) fail(origin_of_(key), expected, got);
  }
  void finite(double v, const std::string& key) const {
    require(std::isfinite(v), key, "a finite number", format_number(v));
  }
  void positive(double v, const std::string& key) const {
    require(std::isfinite(v) && v > 0, key, "a number > 0", format_number(v));
  }
  void non_negative(double v, const std::string& key) const {
    require(std::isfinite(v) && v >= 0, key, "a number >= 0", format_number(v));
  }
  void integer_in(int v, int lo, int hi, const std::string& key) const {
    require(v >= lo && v <= hi, key,
            "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
            std::to_string(v));
  }
  void at_least(int v, int lo, const std::string& key) const {
    require(v >= lo, key, "an integer >= " + std::to_string(lo), std::to_string(v));
  }
  // lo <= v < hi, or lo <= v <= hi with `closed_above`.
  void in_interval(double v, double lo, double hi, bool closed_above,
                   const std::string& key) const {
    const bool ok = std::isfinite(v) && v >= lo && (closed_above ? v <= hi : v < hi);
    require(ok, key,
            "a number in [" + format_number(lo) + ", " + format_number(hi) +
                (closed_above ? "]" : ")"),
            format_number(v));
  }

 private:
  OriginOf origin_of_;
};

void check_coefficient_table(const Checker& check,
                             const std::vector<std::array<double, 2>>& pairs,
                             const std::string& key, bool coefficient_non_negative) {
  check.require(!pairs.empty(), key, "at least one [a, C] pair", "an empty array");
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto [a, coefficient] = pairs[i];
    const std::string which = "pair " + std::to_string(i + 1);
    check.require(std::isfinite(a) && a >= 0, key, "spin ratios a >= 0",
                  "a = " + format_number(a) + " in " + which);
    check.require(std::isfinite(coefficient), key, "finite coefficients",
                  format_number(coefficient) + " in " + which);
    if (coefficient_non_negative)
      check.require(coefficient >= 0, key, "drag coefficients >= 0",
                    format_number(coefficient) + " in " + which);
    if (i > 0)
      check.require(a > pairs[i - 1][0], key, "strictly increasing spin ratios",
                    "a = " + format_number(a) + " after a = " + format_number(pairs[i - 1][0]) +
                        " in " + which);
  }
}

void check_vec3(const Checker& check, const Vec3& v, const std::string& key) {
  for (double component : v)
    check.require(std::isfinite(component), key, "3 finite numbers",
                  "a component " + format_number(component));
}

void validate_case(const Case& c, const OriginOf& origin_of) {
  const Checker check(origin_of);
  check.require(!c.name.empty(), "name", "a non-empty string", "an empty string");

  const auto& pipe = c.pipe;
  check.positive(pipe.length, "pipe.length");
  check.positive(pipe.outer_diameter, "pipe.outer_diameter");
  check.require(std::isfinite(pipe.inner_diameter) && pipe.inner_diameter >= 0 &&
                    pipe.inner_diameter < pipe.outer_diameter,
                "pipe.inner_diameter",
                "a number >= 0 and < outer_diameter = " + format_number(pipe.outer_diameter),
                format_number(pipe.inner_diameter));
  check.positive(pipe.density, "pipe.density");

  const auto& material = c.material;
  if (material.model == MaterialModel::Hookean) {
    check.positive(material.youngs_modulus, "material.youngs_modulus");
    check.require(std::isfinite(material.poisson_ratio) && material.poisson_ratio > -1 &&
                      material.poisson_ratio < 0.5,
                  "material.poisson_ratio", "a number in (-1, 0.5)",
                  format_number(material.poisson_ratio));
  } else {
    check.non_negative(material.c10, "material.c10");
    check.finite(material.c01, "material.c01");
    if (material.model == MaterialModel::NeoHookean)
      check.require(material.c01 == 0, "material.c01", "0 for model \"neo-hookean\"",
                    format_number(material.c01));
    check.require(material.c10 + material.c01 > 0, "material.c01",
                  "c10 + c01 > 0 (the shear modulus is 2 (c10 + c01))",
                  "c10 + c01 = " + format_number(material.c10 + material.c01));
    check.positive(material.bulk_modulus, "material.bulk_modulus");
  }

  const auto& damping = c.damping;
  check.in_interval(damping.ratio, 0.0, 1.0, false, "damping.ratio");
  if (damping.reference == ReferenceFrequency::Given)
    check.positive(damping.reference_frequency, "damping.reference_frequency");

  const auto& environment = c.environment;
  check.finite(environment.gravity, "environment.gravity");
  check.non_negative(environment.water_density, "environment.water_density");
  check.finite(environment.current_speed, "environment.current_speed");
  check.require(std::isfinite(environment.length_in_air) && environment.length_in_air >= 0 &&
                    environment.length_in_air < pipe.length,
                "environment.length_in_air",
                "a number >= 0 and < pipe.length = " + format_number(pipe.length),
                format_number(environment.length_in_air));

  check.finite(c.drive.rpm, "drive.rpm");

  check.require(c.boundary.top != EndCondition::Guided, "boundary.top",
                "\"clamped\", \"pinned\" or \"free\" (the guide is at the bottom)",
                "\"guided\"");
  check.require(!(c.boundary.top == EndCondition::Free && c.boundary.bottom == EndCondition::Free),
                "boundary.bottom", "a supported end when the top is free (a free-free pipe floats)",
                "\"free\"");

  check.finite(c.bottom_reaction.nr_percent, "bottom_reaction.nr_percent");

  const auto& hydro = c.hydro;
  check.finite(hydro.fx_scale, "hydro.fx_scale");
  check.finite(hydro.fy_scale, "hydro.fy_scale");
  check.finite(hydro.fz_scale, "hydro.fz_scale");
  check.non_negative(hydro.added_mass_coefficient, "hydro.added_mass_coefficient");
  check_coefficient_table(check, hydro.drag, "hydro.drag", true);
  check_coefficient_table(check, hydro.lift, "hydro.lift", false);
  check.non_negative(hydro.tangential_drag, "hydro.tangential_drag");
  check.positive(hydro.table_reference_speed, "hydro.table_reference_speed");
  check.integer_in(hydro.table_degree, 1, 6, "hydro.table_degree");
  if (hydro.model == HydroModel::Table) {
    check.require(!hydro.table.empty(), "hydro.table",
                  "a force table file (required for model \"table\")", "nothing");
    std::error_code error;
    check.require(fs::is_regular_file(hydro.table, error), "hydro.table", "an existing file",
                  in_quotes(hydro.table.string()));
  }

  for (std::size_t i = 0; i < c.loads.size(); ++i) {
    const auto& load = c.loads[i];
    const std::string prefix = "load." + std::to_string(i) + ".";
    check_vec3(check, load.force, prefix + "force");
    if (load.kind == LoadKind::Distributed) {
      check.require(std::isfinite(load.s_from) && load.s_from >= 0 && load.s_from < pipe.length,
                    prefix + "s_from",
                    "a number >= 0 and < pipe.length = " + format_number(pipe.length),
                    format_number(load.s_from));
      check.require(std::isfinite(load.s_to) && load.s_to > load.s_from &&
                        load.s_to <= pipe.length,
                    prefix + "s_to",
                    "a number > s_from = " + format_number(load.s_from) +
                        " and <= pipe.length = " + format_number(pipe.length),
                    format_number(load.s_to));
    } else {
      check_vec3(check, load.moment, prefix + "moment");
      check.in_interval(load.s, 0.0, pipe.length, true, prefix + "s");
    }
  }

  const auto& mesh = c.mesh;
  check.integer_in(mesh.elements, 1, 100000, "mesh.elements");
  // A fraction of the peak in simulate, sigma in a fit.
  check.in_interval(mesh.tolerance, 0.0, 100.0, false, "mesh.tolerance");
  check.in_interval(mesh.grading, 1.0, 1000.0, true, "mesh.grading");
  // The elastic line's axial strain is quadratic along the element: 2 points
  // would leave one of its modes without energy.
  check.integer_in(mesh.axial_points, mesh.element == ElementFormulation::ElasticLine ? 3 : 2, 10,
                   "mesh.axial_points");
  check.integer_in(mesh.radial_points, 1, 10, "mesh.radial_points");
  check.integer_in(mesh.angular_points, 8, 64, "mesh.angular_points");

  const auto& solver = c.solver;
  // Each trial mesh of "auto" is a full solve: steady only.
  check.require(!mesh.auto_elements || solver.method == SolverMethod::Steady, "mesh.elements",
                "an integer with solver.method = \"transient\" (\"auto\" needs the steady solver)",
                "\"auto\"");
  check.at_least(solver.max_iterations, 1, "solver.max_iterations");
  check.positive(solver.tolerance, "solver.tolerance");
  check.at_least(solver.max_load_steps, 1, "solver.max_load_steps");

  const auto& transient = c.transient;
  check.positive(transient.time_step, "transient.time_step");
  check.positive(transient.end_time, "transient.end_time");
  check.non_negative(transient.ramp_time, "transient.ramp_time");
  check.in_interval(transient.spectral_radius, 0.0, 1.0, true, "transient.spectral_radius");
  check.positive(transient.steady_tolerance, "transient.steady_tolerance");
  check.at_least(transient.average_revolutions, 1, "transient.average_revolutions");
}

// ---------------------------------------------------------------- reading --

template <class Enum>
using Choices = std::initializer_list<std::pair<std::string_view, Enum>>;

template <class Enum>
std::string list_choices(Choices<Enum> choices) {
  std::string text;
  std::size_t i = 0;
  for (const auto& choice : choices) {
    if (i > 0) text += (i + 1 == choices.size()) ? " or " : ", ";
    text.append(1, '"').append(choice.first).append(1, '"');
    ++i;
  }
  return text;
}

// Small-strain moduli from the canonical hyperelastic constants; every input
// path goes through this, so a written and re-read case is bit-identical.
void fill_engineering_constants(MaterialSpec& m) {
  const double mu = 2.0 * (m.c10 + m.c01);
  const double kappa = m.bulk_modulus;
  m.youngs_modulus = 9.0 * kappa * mu / (3.0 * kappa + mu);
  m.poisson_ratio = (3.0 * kappa - 2.0 * mu) / (2.0 * (3.0 * kappa + mu));
}

// Reads the (override-applied) TOML tree into a Case, checking types and
// which keys may appear together; value ranges are validate_case()'s job.
class CaseReader {
 public:
  CaseReader(const Origins& origins, fs::path base_directory)
      : origins_(origins), base_directory_(std::move(base_directory)) {}

  Case read(const toml::table& root) const {
    Case c;
    check_unknown_keys(root, "", kTopLevelKeys);
    if (const auto* node = root.get("name")) c.name = string_value(*node, "name");

    if (const auto* t = table(root, "pipe")) {
      number(*t, "pipe", "length", c.pipe.length);
      number(*t, "pipe", "outer_diameter", c.pipe.outer_diameter);
      number(*t, "pipe", "inner_diameter", c.pipe.inner_diameter);
      number(*t, "pipe", "density", c.pipe.density);
      boolean(*t, "pipe", "flooded", c.pipe.flooded);
    }
    if (const auto* t = table(root, "material")) read_material(*t, c.material);
    if (const auto* t = table(root, "damping")) read_damping(*t, c.damping);
    if (const auto* t = table(root, "environment")) {
      number(*t, "environment", "gravity", c.environment.gravity);
      number(*t, "environment", "water_density", c.environment.water_density);
      number(*t, "environment", "current_speed", c.environment.current_speed);
      number(*t, "environment", "length_in_air", c.environment.length_in_air);
    }
    if (const auto* t = table(root, "drive")) number(*t, "drive", "rpm", c.drive.rpm);
    if (const auto* t = table(root, "boundary")) {
      const Choices<EndCondition> ends = {{"clamped", EndCondition::Clamped},
                                          {"pinned", EndCondition::Pinned},
                                          {"guided", EndCondition::Guided},
                                          {"free", EndCondition::Free}};
      choice(*t, "boundary", "top", ends, c.boundary.top);
      choice(*t, "boundary", "bottom", ends, c.boundary.bottom);
    }
    if (const auto* t = table(root, "bottom_reaction")) {
      number(*t, "bottom_reaction", "nr_percent", c.bottom_reaction.nr_percent);
      choice(*t, "bottom_reaction", "basis",
             Choices<WeightBasis>{{"dry-weight", WeightBasis::DryWeight},
                                  {"submerged-weight", WeightBasis::SubmergedWeight}},
             c.bottom_reaction.basis);
    }
    if (const auto* t = table(root, "hydro")) read_hydro(*t, c.hydro);
    if (const auto* node = root.get("load")) c.loads = read_loads(*node);
    if (const auto* t = table(root, "mesh")) {
      if (const auto* node = t->get("elements"); node && node->is_string()) {
        if (node->as_string()->get() != "auto")
          type_error("mesh.elements", *node, "an integer or \"auto\"");
        c.mesh.auto_elements = true;
      } else {
        integer(*t, "mesh", "elements", c.mesh.elements);
      }
      number(*t, "mesh", "tolerance", c.mesh.tolerance);
      number(*t, "mesh", "grading", c.mesh.grading);
      choice(*t, "mesh", "element",
             Choices<ElementFormulation>{{"elastic-line", ElementFormulation::ElasticLine},
                                         {"continuum", ElementFormulation::Continuum}},
             c.mesh.element);
      integer(*t, "mesh", "axial_points", c.mesh.axial_points);
      integer(*t, "mesh", "radial_points", c.mesh.radial_points);
      integer(*t, "mesh", "angular_points", c.mesh.angular_points);
    }
    if (const auto* t = table(root, "solver")) {
      choice(*t, "solver", "method",
             Choices<SolverMethod>{{"steady", SolverMethod::Steady},
                                   {"transient", SolverMethod::Transient}},
             c.solver.method);
      integer(*t, "solver", "max_iterations", c.solver.max_iterations);
      number(*t, "solver", "tolerance", c.solver.tolerance);
      integer(*t, "solver", "max_load_steps", c.solver.max_load_steps);
    }
    if (const auto* t = table(root, "transient")) {
      number(*t, "transient", "time_step", c.transient.time_step);
      number(*t, "transient", "end_time", c.transient.end_time);
      number(*t, "transient", "ramp_time", c.transient.ramp_time);
      number(*t, "transient", "spectral_radius", c.transient.spectral_radius);
      number(*t, "transient", "steady_tolerance", c.transient.steady_tolerance);
      integer(*t, "transient", "average_revolutions", c.transient.average_revolutions);
    }
    return c;
  }

 private:
  static std::string join(std::string_view prefix, std::string_view key) {
    return prefix.empty() ? std::string(key) : std::string(prefix) + "." + std::string(key);
  }

  [[noreturn]] void type_error(const std::string& key, const toml::node& node,
                               std::string_view expected) const {
    fail(origins_.of(key, &node), expected, describe(node));
  }

  void check_unknown_keys(const toml::table& t, std::string_view prefix,
                          std::span<const std::string_view> known) const {
    for (const auto& [k, node] : t) {
      if (contains(known, k.str())) continue;
      std::vector<std::string> candidates;
      for (auto name : known) candidates.push_back(join(prefix, name));
      const std::string key = join(prefix, k.str());
      // The key's own position is better than its value's (a table's value
      // starts at its first entry).
      const std::string origin =
          k.source().begin.line > 0
              ? origins_.file() + ":" + std::to_string(k.source().begin.line) + ": " + key
              : origins_.of(key, &node);
      throw InputError(origin + ": unknown key" + suggestion(key, candidates));
    }
  }

  // The sub-table `name` of the root, checked for unknown keys; null if absent.
  const toml::table* table(const toml::table& root, std::string_view name) const {
    const auto* node = root.get(name);
    if (!node) return nullptr;
    const auto* t = node->as_table();
    if (!t) type_error(std::string(name), *node, "a table");
    check_unknown_keys(*t, name, keys_of_table(name));
    return t;
  }

  double number_value(const toml::node& node, const std::string& key) const {
    if (const auto* f = node.as_floating_point()) return f->get();
    if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
    type_error(key, node, "a number");
  }

  std::string string_value(const toml::node& node, const std::string& key) const {
    if (const auto* s = node.as_string()) return s->get();
    type_error(key, node, "a string");
  }

  void number(const toml::table& t, std::string_view prefix, std::string_view name,
              double& out) const {
    if (const auto* node = t.get(name)) out = number_value(*node, join(prefix, name));
  }

  void integer(const toml::table& t, std::string_view prefix, std::string_view name,
               int& out) const {
    const auto* node = t.get(name);
    if (!node) return;
    const auto* i = node->as_integer();
    if (!i) type_error(join(prefix, name), *node, "an integer");
    const std::int64_t value = i->get();
    if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
      type_error(join(prefix, name), *node, "an integer of a sensible size");
    out = static_cast<int>(value);
  }

  void boolean(const toml::table& t, std::string_view prefix, std::string_view name,
               bool& out) const {
    const auto* node = t.get(name);
    if (!node) return;
    const auto* b = node->as_boolean();
    if (!b) type_error(join(prefix, name), *node, "true or false");
    out = b->get();
  }

  template <class Enum>
  Enum choice_value(const toml::node& node, const std::string& key,
                    Choices<Enum> choices) const {
    if (const auto* s = node.as_string()) {
      for (const auto& [name, value] : choices)
        if (s->get() == name) return value;
    }
    type_error(key, node, list_choices(choices));
  }

  template <class Enum>
  void choice(const toml::table& t, std::string_view prefix, std::string_view name,
              Choices<Enum> choices, Enum& out) const {
    if (const auto* node = t.get(name)) out = choice_value(*node, join(prefix, name), choices);
  }

  Vec3 vec3_value(const toml::node& node, const std::string& key) const {
    const auto* a = node.as_array();
    if (!a || a->size() != 3) type_error(key, node, "an array of 3 numbers");
    Vec3 v{};
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& element = *a->get(i);
      if (!element.is_number()) type_error(key, element, "an array of 3 numbers");
      v[i] = number_value(element, key);
    }
    return v;
  }

  std::vector<std::array<double, 2>> pairs_value(const toml::node& node,
                                                 const std::string& key) const {
    constexpr auto kExpected = "an array of [a, C] pairs, e.g. [[0.0, 1.0], [3.0, 1.0]]";
    const auto* a = node.as_array();
    if (!a) type_error(key, node, kExpected);
    std::vector<std::array<double, 2>> pairs;
    for (const auto& element : *a) {
      const auto* pair = element.as_array();
      if (!pair || pair->size() != 2 || !pair->get(0)->is_number() ||
          !pair->get(1)->is_number())
        type_error(key, element, kExpected);
      pairs.push_back({number_value(*pair->get(0), key), number_value(*pair->get(1), key)});
    }
    return pairs;
  }

  void read_material(const toml::table& t, MaterialSpec& m) const {
    choice(t, "material", "model",
           Choices<MaterialModel>{{"hookean", MaterialModel::Hookean},
                                  {"neo-hookean", MaterialModel::NeoHookean},
                                  {"mooney-rivlin", MaterialModel::MooneyRivlin}},
           m.model);
    boolean(t, "material", "locking_cure", m.locking_cure);
    const std::string model_name = std::string("model \"") + to_string(m.model) + "\"";

    // A key that does not belong to the chosen law or parameter set.
    const auto reject = [&](std::string_view name, const std::string& why) {
      if (const auto* node = t.get(name))
        fail(origins_.of(join("material", name), node), "no " + std::string(name) + " " + why,
             describe(*node));
    };
    const auto value_of = [&](std::string_view name, const std::string& why) {
      const auto* node = t.get(name);
      if (!node)
        fail(origins_.of(join("material", name), nullptr), "a number (" + why + ")", "nothing");
      return number_value(*node, join("material", name));
    };
    const Checker check([&](const std::string& key) { return origins_.of(key); });

    if (m.model == MaterialModel::Hookean) {
      const std::string why = "for " + model_name + ", which takes youngs_modulus and poisson_ratio";
      for (auto name : {"c10"sv, "c01"sv, "bulk_modulus"sv, "shear_modulus"sv, "c01_fraction"sv})
        reject(name, why);
      number(t, "material", "youngs_modulus", m.youngs_modulus);
      number(t, "material", "poisson_ratio", m.poisson_ratio);
      m.c10 = m.c01 = m.bulk_modulus = 0.0;
      return;
    }

    const bool mooney_rivlin = m.model == MaterialModel::MooneyRivlin;
    if (!mooney_rivlin) {
      reject("c01", "for " + model_name + " (c01 is for \"mooney-rivlin\")");
      reject("c01_fraction", "for " + model_name + " (c01_fraction is for \"mooney-rivlin\")");
    }
    const bool by_constants = t.contains("c10") || t.contains("c01");
    const bool by_engineering = t.contains("youngs_modulus") || t.contains("poisson_ratio");
    const bool by_shear = t.contains("shear_modulus");
    const int sets = int(by_constants) + int(by_engineering) + int(by_shear);
    const std::string sets_text = "(c10, bulk_modulus), (youngs_modulus, poisson_ratio) or "
                                  "(shear_modulus, bulk_modulus)";
    if (sets == 0)
      fail(origins_.of("material", &t),
           "one of " + sets_text + " for " + model_name, "none of them");
    if (sets > 1) {
      const auto* second = by_shear ? "shear_modulus" : "youngs_modulus";
      if (!t.contains(second)) second = "poisson_ratio";
      fail(origins_.of(join("material", second), t.get(second)),
           "one parameter set of " + sets_text, "keys of more than one set");
    }

    double fraction = 0.0;
    if (t.contains("c01_fraction")) {
      fraction = value_of("c01_fraction", "");
      check.in_interval(fraction, 0.0, 1.0, false, "material.c01_fraction");
    }
    if (by_constants) {
      reject("c01_fraction", "with c10 (give c01)");
      m.c10 = value_of("c10", "required with c01");
      m.c01 = t.contains("c01") ? value_of("c01", "") : 0.0;
      m.bulk_modulus = value_of("bulk_modulus", "required with c10");
      check.non_negative(m.c10, "material.c10");
      check.finite(m.c01, "material.c01");
      check.require(m.c10 + m.c01 > 0, t.contains("c01") ? "material.c01" : "material.c10",
                    "c10 + c01 > 0 (the shear modulus is 2 (c10 + c01))",
                    "c10 + c01 = " + format_number(m.c10 + m.c01));
      check.positive(m.bulk_modulus, "material.bulk_modulus");
    } else {
      double mu = 0.0, kappa = 0.0;
      if (by_engineering) {
        reject("bulk_modulus", "with youngs_modulus and poisson_ratio");
        const double youngs = value_of("youngs_modulus", "required with poisson_ratio");
        const double poisson = value_of("poisson_ratio", "required with youngs_modulus");
        check.positive(youngs, "material.youngs_modulus");
        check.require(std::isfinite(poisson) && poisson > -1 && poisson < 0.5,
                      "material.poisson_ratio", "a number in (-1, 0.5)", format_number(poisson));
        mu = youngs / (2.0 * (1.0 + poisson));
        kappa = youngs / (3.0 * (1.0 - 2.0 * poisson));
      } else {
        mu = value_of("shear_modulus", "");
        kappa = value_of("bulk_modulus", "required with shear_modulus");
        check.positive(mu, "material.shear_modulus");
        check.positive(kappa, "material.bulk_modulus");
      }
      m.c01 = fraction * mu / 2.0;
      m.c10 = mu / 2.0 - m.c01;
      m.bulk_modulus = kappa;
    }
    fill_engineering_constants(m);
  }

  void read_damping(const toml::table& t, DampingSpec& d) const {
    number(t, "damping", "ratio", d.ratio);
    if (const auto* node = t.get("reference_frequency")) {
      if (node->is_number()) {
        d.reference = ReferenceFrequency::Given;
        d.reference_frequency = number_value(*node, "damping.reference_frequency");
      } else if (node->is_string()) {
        d.reference = choice_value(
            *node, "damping.reference_frequency",
            Choices<ReferenceFrequency>{{"clamped-clamped", ReferenceFrequency::ClampedClamped},
                                        {"clamped-free", ReferenceFrequency::ClampedFree},
                                        {"pinned-pinned", ReferenceFrequency::PinnedPinned}});
      } else {
        type_error("damping.reference_frequency", *node,
                   "\"clamped-clamped\", \"clamped-free\", \"pinned-pinned\" or a frequency in "
                   "rad/s");
      }
    }
    choice(t, "damping", "split",
           Choices<DampingSplit>{{"uniform", DampingSplit::Uniform},
                                 {"htun2020", DampingSplit::Htun2020}},
           d.split);
  }

  void read_hydro(const toml::table& t, HydroSpec& h) const {
    choice(t, "hydro", "model",
           Choices<HydroModel>{{"none", HydroModel::None},
                               {"crossflow", HydroModel::Crossflow},
                               {"table", HydroModel::Table}},
           h.model);
    number(t, "hydro", "fx_scale", h.fx_scale);
    number(t, "hydro", "fy_scale", h.fy_scale);
    number(t, "hydro", "fz_scale", h.fz_scale);
    number(t, "hydro", "added_mass_coefficient", h.added_mass_coefficient);
    if (const auto* node = t.get("drag")) h.drag = pairs_value(*node, "hydro.drag");
    if (const auto* node = t.get("lift")) h.lift = pairs_value(*node, "hydro.lift");
    number(t, "hydro", "tangential_drag", h.tangential_drag);
    if (const auto* node = t.get("table")) {
      // Relative to the case file; "" means no table.
      const std::string name = string_value(*node, "hydro.table");
      h.table = name.empty() ? fs::path{} : (base_directory_ / name).lexically_normal();
    }
    number(t, "hydro", "table_reference_speed", h.table_reference_speed);
    choice(t, "hydro", "table_interpolation",
           Choices<TableInterpolation>{{"polynomial", TableInterpolation::Polynomial},
                                       {"bilinear", TableInterpolation::Bilinear}},
           h.table_interpolation);
    integer(t, "hydro", "table_degree", h.table_degree);
  }

  std::vector<LoadSpec> read_loads(const toml::node& node) const {
    const auto* array = node.as_array();
    if (!array) type_error("load", node, "an array of tables ([[load]])");
    std::vector<LoadSpec> loads;
    for (std::size_t i = 0; i < array->size(); ++i) {
      const std::string prefix = "load." + std::to_string(i);
      const auto& element = *array->get(i);
      const auto* t = element.as_table();
      if (!t) type_error(prefix, element, "a table");
      check_unknown_keys(*t, prefix, kLoadKeys);
      LoadSpec load;
      const auto* kind = t->get("kind");
      if (!kind)
        fail(origins_.of(prefix + ".kind", nullptr), "\"distributed\" or \"point\"", "nothing");
      load.kind = choice_value(*kind, prefix + ".kind",
                               Choices<LoadKind>{{"distributed", LoadKind::Distributed},
                                                 {"point", LoadKind::Point}});
      const auto required = [&](std::string_view name, std::string_view kind_name) {
        const auto* value = t->get(name);
        if (!value)
          fail(origins_.of(join(prefix, name), nullptr),
               "a number (required for a " + std::string(kind_name) + " load)", "nothing");
        return number_value(*value, join(prefix, name));
      };
      const auto reject = [&](std::string_view name, std::string_view kind_name) {
        if (const auto* value = t->get(name))
          fail(origins_.of(join(prefix, name), value),
               "no " + std::string(name) + " for a " + std::string(kind_name) + " load",
               describe(*value));
      };
      if (const auto* force = t->get("force")) load.force = vec3_value(*force, prefix + ".force");
      if (load.kind == LoadKind::Distributed) {
        reject("s", "distributed");
        reject("moment", "distributed");
        number(*t, prefix, "s_from", load.s_from);
        load.s_to = required("s_to", "distributed");
      } else {
        reject("s_from", "point");
        reject("s_to", "point");
        load.s = required("s", "point");
        if (const auto* moment = t->get("moment"))
          load.moment = vec3_value(*moment, prefix + ".moment");
      }
      loads.push_back(load);
    }
    return loads;
  }

  const Origins& origins_;
  fs::path base_directory_;
};

// -------------------------------------------------------------- overrides --

// Applies one "KEY=VALUE" to the tree, creating tables (and a [[load]] one
// past the end) as needed; returns the canonical key it set.
std::string apply_override(toml::table& root, const std::string& assignment,
                           const std::string& file) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0)
    throw InputError(file + ": --set " + assignment + ": expected KEY=VALUE, got " +
                     in_quotes(assignment));
  std::string key = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);
  key.erase(key.find_last_not_of(" \t") + 1);
  key.erase(0, key.find_first_not_of(" \t"));

  const auto canonical = canonical_case_key(key);
  if (!canonical) {
    std::vector<std::string> candidates = case_keys();
    const auto parts = split_dotted(key);
    if (parts.size() == 3 && parts[0] == "load")
      for (auto name : kLoadKeys) candidates.push_back("load." + parts[1] + "." + std::string(name));
    throw InputError(file + ": --set " + key + ": unknown key" + suggestion(key, candidates));
  }

  // A bare word (or anything that is not one TOML value) is a string.
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
  }
  if (parsed.size() != 1 || !parsed.contains("v")) {
    parsed = toml::table{};
    parsed.insert("v", text);
  }
  const toml::node& value = *parsed.get("v");

  const auto parts = split_dotted(*canonical);
  const auto origin_of_node = [&](const std::string& name, const toml::node* node) {
    return Origins(file, &root, {}).of(name, node);
  };
  if (parts.size() == 1) {
    root.insert_or_assign(parts[0], value);
    return *canonical;
  }
  toml::table* target = nullptr;
  if (parts[0] == "load") {
    if (!root.contains("load")) root.insert("load", toml::array{});
    auto* loads = root.get("load")->as_array();
    if (!loads) fail(origin_of_node("load", root.get("load")), "an array of tables ([[load]])",
                     describe(*root.get("load")));
    const std::size_t index = *parse_index(parts[1]);
    if (index > loads->size())
      throw InputError(file + ": --set " + *canonical + ": expected a load index <= " +
                       std::to_string(loads->size()) + " (the case has " +
                       std::to_string(loads->size()) + " [[load]] tables), got " + parts[1]);
    if (index == loads->size()) loads->push_back(toml::table{});
    target = loads->get(index)->as_table();
    if (!target)
      fail(origin_of_node("load." + parts[1], loads->get(index)), "a table",
           describe(*loads->get(index)));
  } else {
    if (!root.contains(parts[0])) root.insert(parts[0], toml::table{});
    target = root.get(parts[0])->as_table();
    if (!target) fail(origin_of_node(parts[0], root.get(parts[0])), "a table",
                      describe(*root.get(parts[0])));
  }
  target->insert_or_assign(parts.back(), value);
  return *canonical;
}

std::string read_text_file(const fs::path& path) {
  std::error_code error;
  std::ifstream in;
  if (!fs::is_directory(path, error)) in.open(path, std::ios::binary);
  if (!in.is_open() || !in) throw InputError(path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": cannot read");
  return text.str();
}

}  // namespace

// ------------------------------------------------------------- public API --

Case parse_case(const std::string& toml_text, const std::filesystem::path& source,
                const std::vector<std::string>& overrides) {
  const std::string file = source.empty() ? std::string("<case>") : source.string();
  toml::table root;
  try {
    root = toml::parse(toml_text, file);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    throw InputError(file + ":" + std::to_string(begin.line) + ":" +
                     std::to_string(begin.column) + ": " + std::string(error.description()));
  }

  std::set<std::string> overridden;
  for (const auto& assignment : overrides) overridden.insert(apply_override(root, assignment, file));

  const Origins origins(file, &root, overridden);
  const fs::path base_directory =
      source.empty() ? fs::current_path() : fs::absolute(source).parent_path();
  Case c = CaseReader(origins, base_directory).read(root);
  c.source = source;
  validate_case(c, [&](const std::string& key) { return origins.of(key); });
  return c;
}

Case read_case(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  return parse_case(read_text_file(path), path, overrides);
}

void validate(const Case& c, const std::string& where) {
  validate_case(c, [&](const std::string& key) { return where + ": " + key; });
}

std::vector<std::string> case_keys() {
  std::vector<std::string> keys;
  for (auto table : kTopLevelKeys) {
    if (table == "name") {
      keys.emplace_back(table);
      continue;
    }
    for (auto key : keys_of_table(table))
      keys.push_back(std::string(table) + (table == "load" ? ".<index>." : ".") + std::string(key));
  }
  return keys;
}

}  // namespace ancfit
