// The declaration of every case key (include/ancfit/case/schema.hpp).  Add a
// key here, add its field to case.hpp, and the reader, writer, validator,
// --set, parameter paths and docs/case-keys.md follow (regenerate the last
// with `ancfit check --keys > docs/case-keys.md`; a test compares them).
#include "ancfit/case/schema.hpp"

#include <cmath>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

using Kind = KeyBound::Kind;
using Pairs = std::vector<std::array<double, 2>>;

// get/set of a field reached by `ref` (a generic lambda, so that one
// expression serves the const and the non-const Case).
template <class T, class Ref>
void bind(CaseKey& key, Ref ref) {
  key.get = [ref](const Case& c) -> KeyValue { return T(ref(c)); };
  key.set = [ref](Case& c, const KeyValue& v) { ref(c) = std::get<T>(v); };
}

template <class Ref>
void bind_choice(CaseKey& key, Ref ref) {
  key.get = [ref, choices = key.choices](const Case& c) -> KeyValue {
    return choices.at(static_cast<std::size_t>(ref(c)));
  };
  key.set = [ref, choices = key.choices](Case& c, const KeyValue& v) {
    const auto& word = std::get<std::string>(v);
    for (std::size_t i = 0; i < choices.size(); ++i)
      if (choices[i] == word) {
        ref(c) = static_cast<std::remove_reference_t<decltype(ref(c))>>(i);
        return;
      }
    throw std::logic_error("schema: " + word + " is not a choice");
  };
}

// Keys are added in file order.  Room is reserved so that the references
// add() returns stay valid while a declaration adds more keys.
struct Builder : KeyListBuilder<CaseKey> {
  template <class Ref>
  CaseKey& number(std::string name, std::string unit, KeyBound bound, std::string doc, Ref ref) {
    CaseKey& key = add(std::move(name), KeyType::Number, std::move(unit), bound, std::move(doc));
    bind<double>(key, ref);
    return key;
  }
  template <class Ref>
  CaseKey& integer(std::string name, KeyBound bound, std::string doc, Ref ref) {
    CaseKey& key = add(std::move(name), KeyType::Integer, "", bound, std::move(doc));
    bind<int>(key, ref);
    return key;
  }
  template <class Ref>
  CaseKey& boolean(std::string name, std::string doc, Ref ref) {
    CaseKey& key = add(std::move(name), KeyType::Boolean, "", {}, std::move(doc));
    bind<bool>(key, ref);
    return key;
  }
  template <class Ref>
  CaseKey& choice(std::string name, std::vector<std::string> choices, std::string doc, Ref ref) {
    CaseKey& key = add(std::move(name), KeyType::Choice, "", {}, std::move(doc));
    key.choices = std::move(choices);
    bind_choice(key, ref);
    return key;
  }
  // Declared for the docs, --set and the unknown-key check; case_reader.cpp
  // reads it, case_writer.cpp writes it and validate.cpp checks it.
  CaseKey& by_hand(std::string name, KeyType type, std::string unit, std::string default_text, std::string doc) {
    CaseKey& key = add(std::move(name), type, std::move(unit), {}, std::move(doc));
    key.handling = KeyHandling::ByHand;
    key.default_text = std::move(default_text);
    return key;
  }
};

using namespace bounds;

bool hookean(const Case& c) { return c.material.model == MaterialModel::Hookean; }
bool hyperelastic(const Case& c) { return !hookean(c); }
bool mooney_rivlin(const Case& c) { return c.material.model == MaterialModel::MooneyRivlin; }

// A field of the case, for the const and the non-const Case alike.
#define ANCFIT_FIELD(path) \
  [](auto& c) -> auto& { return c.path; }

// Long by design: the whole schema, one statement per key in file order,
// reads best as one list.
std::vector<CaseKey> declare_keys() {
  Builder b;
  b.add("name", KeyType::String, "", {}, "the case's name in summaries, reports and plots");
  bind<std::string>(b.keys.back(), ANCFIT_FIELD(name));

  b.table = "pipe";
  for (auto& key :
       {&b.number("length", "m", positive, "unstretched length, top support to bottom end", ANCFIT_FIELD(pipe.length)),
        &b.number("outer_diameter", "m", positive, "outer diameter of the annulus", ANCFIT_FIELD(pipe.outer_diameter)),
        &b.number("inner_diameter", "m", {}, "bore diameter, 0 for a solid rod (>= 0 and < outer_diameter)",
                  ANCFIT_FIELD(pipe.inner_diameter)),
        &b.number("density", "kg/m^3", positive, "density of the pipe material", ANCFIT_FIELD(pipe.density))})
    key->parameter = true;
  b.boolean("flooded", "the bore below the waterline is full of water, whose weight the pipe carries",
            ANCFIT_FIELD(pipe.flooded));

  b.table = "material";
  b.choice("model", {"hookean", "neo-hookean", "mooney-rivlin"}, "the constitutive law (docs/locking.md)",
           ANCFIT_FIELD(material.model));
  {
    // The hyperelastic laws take one of three parameter sets, read by hand;
    // the writer gives the canonical one.
    CaseKey* youngs =
        &b.number("youngs_modulus", "Pa", positive,
                  "Young's modulus (hookean; or with poisson_ratio, a hyperelastic law's small-strain set)",
                  ANCFIT_FIELD(material.youngs_modulus));
    CaseKey* poisson = &b.number("poisson_ratio", "", {Kind::Open, -1.0, 0.5}, "Poisson's ratio (as youngs_modulus)",
                                 ANCFIT_FIELD(material.poisson_ratio));
    CaseKey* c10 =
        &b.number("c10", "Pa", non_negative, "Mooney-Rivlin / neo-Hookean constant; shear modulus 2 (c10 + c01)",
                  ANCFIT_FIELD(material.c10));
    CaseKey* c01 = &b.number("c01", "Pa", finite, "Mooney-Rivlin second constant (mooney-rivlin only)",
                             ANCFIT_FIELD(material.c01));
    CaseKey* bulk =
        &b.number("bulk_modulus", "Pa", positive, "bulk modulus of a hyperelastic law (with c10 or shear_modulus)",
                  ANCFIT_FIELD(material.bulk_modulus));
    for (CaseKey* key : {youngs, poisson, c10, c01, bulk}) {
      key->handling = KeyHandling::ReadByHand;
      key->parameter = true;
    }
    youngs->applies = poisson->applies = hookean;
    c10->applies = bulk->applies = hyperelastic;
    c01->applies = mooney_rivlin;
    c10->default_text = bulk->default_text = "one set required";
    c01->default_text = "0";
  }
  for (auto* key : {&b.by_hand("shear_modulus", KeyType::Number, "Pa", "-",
                               "shear modulus 2 (c10 + c01), with bulk_modulus (a hyperelastic set)"),
                    &b.by_hand("c01_fraction", KeyType::Number, "", "0",
                               "c01 / (c10 + c01) for the youngs_modulus or shear_modulus sets, in [0, 1)")}) {
    key->written = false;
    key->parameter = true;
  }
  b.boolean(
      "locking_cure",
      "split the strain energy into a beam and a section part (docs/locking.md); false reproduces the locked element",
      ANCFIT_FIELD(material.locking_cure));

  b.table = "damping";
  b.number("ratio", "", half_open(0.0, 1.0), "internal (Kelvin-Voigt) damping ratio xi at the reference frequency",
           ANCFIT_FIELD(damping.ratio))
      .parameter = true;
  {
    CaseKey& reference = b.by_hand("reference_frequency", KeyType::Number, "rad/s", "\"clamped-clamped\"",
                                   "the first bending frequency of the named beam, or a frequency (a number, rad/s)");
    reference.bound = positive;
    reference.choices = {"clamped-clamped", "clamped-free", "pinned-pinned"};  // ReferenceFrequency's order
    reference.parameter = true;
  }
  b.choice("split", {"uniform", "htun2020"}, "how the damping is shared between the beam and the section parts",
           ANCFIT_FIELD(damping.split));

  b.table = "environment";
  for (auto* key : {&b.number("gravity", "m/s^2", non_negative, "gravitational acceleration along +z (down)",
                              ANCFIT_FIELD(environment.gravity)),
                    &b.number("water_density", "kg/m^3", non_negative,
                              "density of the water (0 only with hydro.model = \"none\": a beam in vacuum)",
                              ANCFIT_FIELD(environment.water_density)),
                    &b.number("current_speed", "m/s", finite, "current (towing) speed along +x",
                              ANCFIT_FIELD(environment.current_speed)),
                    &b.number("length_in_air", "m", non_negative,
                              "length of pipe above the waterline; >= pipe.length: entirely in air (a dry bench test)",
                              ANCFIT_FIELD(environment.length_in_air))})
    key->parameter = true;

  b.table = "drive";
  b.number("rpm", "rev/min", finite, "spin about +z; negative spins the other way", ANCFIT_FIELD(drive.rpm)).parameter =
      true;

  b.table = "boundary";
  const std::vector<std::string> ends = {"clamped", "pinned", "guided", "free"};
  b.choice("top", ends, "top support (not \"guided\")", ANCFIT_FIELD(boundary.top));
  b.choice("bottom", ends, "bottom support (\"guided\": lateral motion held, axial free)",
           ANCFIT_FIELD(boundary.bottom));

  b.table = "bottom_reaction";
  b.number("nr_percent", "%", finite, "upward bottom force as a percentage of the basis weight",
           ANCFIT_FIELD(bottom_reaction.nr_percent))
      .parameter = true;
  b.choice("basis", {"dry-weight", "submerged-weight"}, "the weight nr_percent refers to",
           ANCFIT_FIELD(bottom_reaction.basis));

  b.table = "hydro";
  b.choice("model", {"none", "crossflow", "table"}, "hydrodynamic loads: none, the crossflow law, or a CFD force table",
           ANCFIT_FIELD(hydro.model));
  for (auto* key :
       {&b.number("fx_scale", "", finite, "factor on the in-line (drag) force", ANCFIT_FIELD(hydro.fx_scale)),
        &b.number("fy_scale", "", finite, "factor on the lift (Magnus) force", ANCFIT_FIELD(hydro.fy_scale)),
        &b.number("fz_scale", "", finite, "factor on the axial force", ANCFIT_FIELD(hydro.fz_scale)),
        &b.number("added_mass_coefficient", "", non_negative, "added-mass coefficient C_a of the transient",
                  ANCFIT_FIELD(hydro.added_mass_coefficient))})
    key->parameter = true;
  b.add("drag", KeyType::NumberPairs, "", {}, "(spin ratio, C_D) pairs, spin ratios increasing, C_D >= 0");
  bind<Pairs>(b.keys.back(), ANCFIT_FIELD(hydro.drag));
  b.add("lift", KeyType::NumberPairs, "", {}, "(spin ratio, C_L) pairs, spin ratios increasing");
  bind<Pairs>(b.keys.back(), ANCFIT_FIELD(hydro.lift));
  b.number("tangential_drag", "", non_negative, "skin-friction coefficient along the axis",
           ANCFIT_FIELD(hydro.tangential_drag))
      .parameter = true;
  b.by_hand("table", KeyType::Path, "", "\"\"", "CFD force table (CSV) for model \"table\", relative to the case file");
  b.number("table_reference_speed", "m/s", positive,
           "current speed at which the table was computed (it is read at spin ratio, rpm U_ref / U)",
           ANCFIT_FIELD(hydro.table_reference_speed))
      .parameter = true;
  b.choice("table_interpolation", {"polynomial", "bilinear"}, "interpolation of the table in depth and rpm",
           ANCFIT_FIELD(hydro.table_interpolation));
  b.integer("table_degree", integers(1, 6), "degree of the table's polynomial fit", ANCFIT_FIELD(hydro.table_degree));

  b.table = "load";
  b.by_hand("kind", KeyType::Choice, "", "required", "\"distributed\" (N per m of reference length) or \"point\"")
      .choices = {"distributed", "point"};
  b.by_hand("force", KeyType::Vector3, "N/m or N", "[0, 0, 0]", "force per length (distributed) or force (point)");
  b.by_hand("moment", KeyType::Vector3, "N m", "[0, 0, 0]", "moment of a point load");
  b.by_hand("s_from", KeyType::Number, "m", "0", "start of a distributed load (arc length from the top)");
  b.by_hand("s_to", KeyType::Number, "m", "required", "end of a distributed load, > s_from and <= pipe.length");
  b.by_hand("s", KeyType::Number, "m", "required", "arc length of a point load, in [0, pipe.length]");

  b.table = "mesh";
  // One element has no free lateral coordinate between a clamped top and a
  // guided bottom; 10000 elements of a 1423 m pipe are 0.14 m long, 5 x finer
  // than the reference mesh of docs/element.md.
  b.by_hand(
       "elements", KeyType::Integer, "", "30",
       "number of elements, or \"auto\" (steady only: the smallest of 6, 8, 12, 16, 24, ... within mesh.tolerance)")
      .bound = integers(2, 10000);
  b.number("tolerance", "", half_open(0.0, 100.0),
           "mesh-error tolerance: fraction of the peak deflection in simulate, units of sigma in a fit; 0: 1e-4 / 0.1",
           ANCFIT_FIELD(mesh.tolerance))
      .write_if = [](const Case& c) { return c.mesh.tolerance > 0.0; };
  b.number("grading", "", closed(1.0, 1000.0),
           "ratio of the middle element's length to the end ones' (1: equal elements)", ANCFIT_FIELD(mesh.grading));
  b.choice("element", {"elastic-line", "continuum"}, "element formulation (docs/element.md)",
           ANCFIT_FIELD(mesh.element));
  // Its lower bound depends on the element (validated by hand).
  b.integer("axial_points", {},
            "Gauss points along each element: 3 to 10 for the elastic line, 2 to 10 for the continuum element",
            ANCFIT_FIELD(mesh.axial_points));
  b.integer("radial_points", integers(1, 10), "Gauss-Legendre points through the wall",
            ANCFIT_FIELD(mesh.radial_points));
  b.integer("angular_points", integers(8, 64), "evenly spaced angles around the section",
            ANCFIT_FIELD(mesh.angular_points));

  b.table = "solver";
  b.choice("method", {"steady", "transient"},
           "steady relative equilibrium (Newton) or generalized-alpha time integration", ANCFIT_FIELD(solver.method));
  b.integer("max_iterations", at_least(1), "Newton iterations per load step", ANCFIT_FIELD(solver.max_iterations));
  b.number("tolerance", "", {Kind::OpenClosed, 0.0, 1e-3},
           "residual, relative to the loads, at which Newton stops (above 1e-3 an unmoved pipe would pass)",
           ANCFIT_FIELD(solver.tolerance));
  b.integer("max_load_steps", at_least(1), "continuation steps before giving up", ANCFIT_FIELD(solver.max_load_steps));
  b.choice("newton_update", {"turning", "linear"},
           "Newton update of the steady solver: nodal frames and element chords turned exactly (at most 0.5 rad an "
           "iteration), or added linearly as before 2026-12 (docs/model-notes.md)",
           ANCFIT_FIELD(solver.newton_update));
  b.choice("damping_path", {"arclength", "natural"},
           "how the steady solver brings in the internal damping after the whole path failed in one step: "
           "pseudo-arclength from the undamped state, through turning points, or damping-factor steps, which stop at a "
           "turning point (docs/model-notes.md)",
           ANCFIT_FIELD(solver.damping_path));
  b.integer("max_path_points", at_least(1), "points of the damping stage's pseudo-arclength path before giving up",
            ANCFIT_FIELD(solver.max_path_points));

  b.table = "transient";
  b.number("time_step", "s", positive, "time step", ANCFIT_FIELD(transient.time_step));
  b.number("end_time", "s", positive, "hard stop", ANCFIT_FIELD(transient.end_time));
  b.number("ramp_time", "s", non_negative, "rpm and current ramp from 0 over this time (0: a step)",
           ANCFIT_FIELD(transient.ramp_time));
  b.number("spectral_radius", "", closed(0.0, 1.0), "generalized-alpha rho_infinity (1: no numerical dissipation)",
           ANCFIT_FIELD(transient.spectral_radius));
  b.number("steady_tolerance", "", positive,
           "profile change over one revolution, relative to the peak, that counts as settled",
           ANCFIT_FIELD(transient.steady_tolerance));
  b.integer("average_revolutions", at_least(1), "revolutions averaged for the output profile",
            ANCFIT_FIELD(transient.average_revolutions));
  return std::move(b.keys);
}

#undef ANCFIT_FIELD

std::string type_name(const CaseKey& key) {
  switch (key.type) {
    case KeyType::Number:
      return "number";
    case KeyType::Integer:
      return "integer";
    case KeyType::Boolean:
      return "bool";
    case KeyType::String:
      return "string";
    case KeyType::Choice:
      return "choice";
    case KeyType::Path:
      return "path";
    case KeyType::NumberPairs:
      return "[[a, C], ...]";
    case KeyType::Vector3:
      return "[x, y, z]";
  }
  return "";
}

std::string value_text(const KeyValue& value) {
  struct Visitor {
    std::string operator()(double v) const { return format_number(v); }
    std::string operator()(int v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return "\"" + v + "\""; }
    std::string operator()(const std::vector<std::array<double, 2>>& pairs) const {
      std::string text = "[";
      for (std::size_t i = 0; i < pairs.size(); ++i)
        text += (i ? ", [" : "[") + format_number(pairs[i][0]) + ", " + format_number(pairs[i][1]) + "]";
      return text + "]";
    }
    std::string operator()(const Vec3& v) const {
      return "[" + format_number(v[0]) + ", " + format_number(v[1]) + ", " + format_number(v[2]) + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

std::string allowed_text(const CaseKey& key) {
  if (!key.choices.empty()) {
    std::string text;
    for (std::size_t i = 0; i < key.choices.size(); ++i) text += (i ? " \\| " : "") + ("`" + key.choices[i] + "`");
    return text;
  }
  return key.bound.text();
}

}  // namespace

std::string CaseKey::dotted() const {
  if (table.empty()) return name;
  return table + (table == "load" ? ".<index>." : ".") + name;
}

const std::vector<CaseKey>& case_schema() {
  static const std::vector<CaseKey> keys = declare_keys();
  return keys;
}

const CaseKey* find_case_key(std::string_view table, std::string_view name) {
  for (const CaseKey& key : case_schema())
    if (key.table == table && key.name == name) return &key;
  return nullptr;
}

const std::string& choice_name(std::string_view table, std::string_view name, int value) {
  const CaseKey* key = find_case_key(table, name);
  if (!key || value < 0 || static_cast<std::size_t>(value) >= key->choices.size())
    throw std::logic_error("schema: no choice " + std::to_string(value) + " of " + std::string(table) + "." +
                           std::string(name));
  return key->choices[static_cast<std::size_t>(value)];
}

std::string case_keys_markdown() {
  std::string text =
      "# Case-file keys\n\n"
      "Generated from the schema (src/case/schema.cpp) by `ancfit check --keys`; a test\n"
      "keeps this page equal to it.  Units are SI except `drive.rpm`.  Every key may be\n"
      "given with `--set table.key=VALUE` (a [[load]] table's keys as `load.<index>.key`).\n"
      "Keys marked *fit* are the numeric parameters a fit or a sensitivity study may vary.\n";
  const Case defaults;
  std::string table = "-";
  for (const CaseKey& key : case_schema()) {
    if (key.table != table) {
      table = key.table;
      text += "\n## " +
              (table.empty()     ? std::string("top level")
               : table == "load" ? "[[load]] (repeatable)"
                                 : "[" + table + "]") +
              "\n\n| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
    }
    const std::string default_text = !key.default_text.empty() ? key.default_text : value_text(key.get(defaults));
    text += "| `" + key.name + "` | " + type_name(key) + " | " + key.unit + " | " + default_text + " | " +
            allowed_text(key) + " | " + key.doc + (key.parameter ? " *(fit)*" : "") + " |\n";
  }
  return text;
}

}  // namespace ancfit
