// Case files: TOML -> overrides -> typed reading -> validation.
//
// Reading is in three passes so that each message can name where a value
// came from: `--set` overrides are applied to the parsed TOML tree
// (overrides.cpp, remembering which keys they touched), the tree is read
// into a Case with type checks (here: the schema's plain keys generically,
// the rest by hand), then validate_case() (validate.cpp) checks every value,
// asking `Origins` for the "file:line: key" of the key it complains about.
#include <toml++/toml.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <set>
#include <string_view>

#include "ancfit/case/case_io.hpp"
#include "ancfit/fem/material.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/text_file.hpp"
#include "messages.hpp"

namespace ancfit {
namespace case_detail {
namespace {

namespace fs = std::filesystem;
using namespace std::string_view_literals;

std::string list_choices(const std::vector<std::string>& choices) {
  std::string text;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) text += (i + 1 == choices.size()) ? " or " : ", ";
    text.append(1, '"').append(choices[i]).append(1, '"');
  }
  return text;
}

// Reads the (override-applied) TOML tree into a Case, checking types and
// which keys may appear together; value ranges are validate_case()'s job.
class CaseReader {
 public:
  CaseReader(const Origins& origins, fs::path base_directory)
      : origins_(origins), base_directory_(std::move(base_directory)) {}

  Case read(const toml::table& root) const {
    Case c;
    check_unknown_keys(root, "", top_level_keys());
    for (const CaseKey& key : case_schema()) {
      if (key.handling != KeyHandling::Generic) continue;
      const toml::table* t = key.table.empty() ? &root : table(root, key.table);
      if (!t) continue;
      if (const auto* node = t->get(key.name)) key.set(c, value(*node, key));
    }
    if (const auto* t = table(root, "material")) read_material(*t, c.material);
    if (const auto* t = table(root, "damping")) read_reference_frequency(*t, c.damping);
    if (const auto* t = table(root, "hydro")) read_table_path(*t, c.hydro);
    if (const auto* node = root.get("load")) c.loads = read_loads(*node);
    if (const auto* t = table(root, "mesh")) read_elements(*t, c.mesh);
    return c;
  }

 private:
  [[noreturn]] void type_error(const std::string& key, const toml::node& node, std::string_view expected) const {
    fail(origins_.of(key, &node), expected, describe(node));
  }

  void check_unknown_keys(const toml::table& t, std::string_view prefix, const std::vector<std::string>& known) const {
    for (const auto& [k, node] : t) {
      if (contains(known, k.str())) continue;
      std::vector<std::string> candidates;
      for (const auto& name : known) candidates.push_back(join(prefix, name));
      const std::string key = join(prefix, k.str());
      // The key's own position is better than its value's (a table's value
      // starts at its first entry).
      const std::string origin = k.source().begin.line > 0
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

  // A plain key's value, type-checked against its declaration.
  KeyValue value(const toml::node& node, const CaseKey& key) const {
    const std::string dotted = key.dotted();
    switch (key.type) {
      case KeyType::Number:
        return number_value(node, dotted);
      case KeyType::Integer:
        return integer_value(node, dotted);
      case KeyType::Boolean:
        if (const auto* b = node.as_boolean()) return b->get();
        type_error(dotted, node, "true or false");
      case KeyType::String:
        return string_value(node, dotted);
      case KeyType::Choice:
        return choice_value(node, dotted, key.choices);
      case KeyType::NumberPairs:
        return pairs_value(node, dotted);
      case KeyType::Vector3:
        return vec3_value(node, dotted);
      case KeyType::Path:
        break;
    }
    throw std::logic_error("schema: " + dotted + " has no generic reader");
  }

  double number_value(const toml::node& node, const std::string& key) const {
    if (const auto* f = node.as_floating_point()) return f->get();
    if (const auto* i = node.as_integer()) return static_cast<double>(i->get());
    type_error(key, node, "a number");
  }

  int integer_value(const toml::node& node, const std::string& key) const {
    const auto* i = node.as_integer();
    if (!i) type_error(key, node, "an integer");
    const std::int64_t value = i->get();
    if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max())
      type_error(key, node, "an integer of a sensible size");
    return static_cast<int>(value);
  }

  std::string string_value(const toml::node& node, const std::string& key) const {
    if (const auto* s = node.as_string()) return s->get();
    type_error(key, node, "a string");
  }

  std::string choice_value(const toml::node& node, const std::string& key,
                           const std::vector<std::string>& choices) const {
    if (const auto* s = node.as_string())
      if (contains(choices, s->get())) return s->get();
    type_error(key, node, list_choices(choices));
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

  std::vector<std::array<double, 2>> pairs_value(const toml::node& node, const std::string& key) const {
    constexpr auto kExpected = "an array of [a, C] pairs, e.g. [[0.0, 1.0], [3.0, 1.0]]";
    const auto* a = node.as_array();
    if (!a) type_error(key, node, kExpected);
    std::vector<std::array<double, 2>> pairs;
    for (const auto& element : *a) {
      const auto* pair = element.as_array();
      if (!pair || pair->size() != 2 || !pair->get(0)->is_number() || !pair->get(1)->is_number())
        type_error(key, element, kExpected);
      pairs.push_back({number_value(*pair->get(0), key), number_value(*pair->get(1), key)});
    }
    return pairs;
  }

  // A key that does not belong to the chosen law or parameter set.
  void reject(const toml::table& t, std::string_view prefix, std::string_view name, const std::string& why) const {
    if (const auto* node = t.get(name))
      fail(origins_.of(join(prefix, name), node), "no " + std::string(name) + " " + why, describe(*node));
  }

  double required(const toml::table& t, std::string_view prefix, std::string_view name, const std::string& why) const {
    const auto* node = t.get(name);
    if (!node) fail(origins_.of(join(prefix, name), nullptr), "a number (" + why + ")", "nothing");
    return number_value(*node, join(prefix, name));
  }

  Checker checker() const {
    return Checker([this](const std::string& key) { return origins_.of(key); });
  }

  // model and locking_cure are plain keys, read before this.
  void read_material(const toml::table& t, MaterialSpec& m) const {
    const std::string model_name = std::string("model \"") + to_string(m.model) + "\"";
    if (m.model == MaterialModel::Hookean) {
      const std::string why = "for " + model_name + ", which takes youngs_modulus and poisson_ratio";
      for (auto name : {"c10"sv, "c01"sv, "bulk_modulus"sv, "shear_modulus"sv, "c01_fraction"sv})
        reject(t, "material", name, why);
      if (const auto* node = t.get("youngs_modulus")) m.youngs_modulus = number_value(*node, "material.youngs_modulus");
      if (const auto* node = t.get("poisson_ratio")) m.poisson_ratio = number_value(*node, "material.poisson_ratio");
      m.c10 = m.c01 = m.bulk_modulus = 0.0;
      return;
    }
    if (m.model != MaterialModel::MooneyRivlin) {
      reject(t, "material", "c01", "for " + model_name + " (c01 is for \"mooney-rivlin\")");
      reject(t, "material", "c01_fraction", "for " + model_name + " (c01_fraction is for \"mooney-rivlin\")");
    }
    read_hyperelastic_set(t, m, model_name);
    fill_small_strain_moduli(m);
  }

  // One of (c10 [, c01], bulk_modulus), (youngs_modulus, poisson_ratio
  // [, c01_fraction]) or (shear_modulus, bulk_modulus [, c01_fraction]).
  void read_hyperelastic_set(const toml::table& t, MaterialSpec& m, const std::string& model_name) const {
    const bool by_constants = t.contains("c10") || t.contains("c01");
    const bool by_engineering = t.contains("youngs_modulus") || t.contains("poisson_ratio");
    const bool by_shear = t.contains("shear_modulus");
    const int sets = int(by_constants) + int(by_engineering) + int(by_shear);
    const std::string sets_text =
        "(c10, bulk_modulus), (youngs_modulus, poisson_ratio) or "
        "(shear_modulus, bulk_modulus)";
    if (sets == 0) fail(origins_.of("material", &t), "one of " + sets_text + " for " + model_name, "none of them");
    if (sets > 1) {
      const auto* second = by_shear ? "shear_modulus" : "youngs_modulus";
      if (!t.contains(second)) second = "poisson_ratio";
      fail(origins_.of(join("material", second), t.get(second)), "one parameter set of " + sets_text,
           "keys of more than one set");
    }
    const Checker check = checker();
    double fraction = 0.0;
    if (t.contains("c01_fraction")) {
      fraction = required(t, "material", "c01_fraction", "");
      check.bound({KeyBound::Kind::HalfOpen, 0.0, 1.0}, fraction, false, "material.c01_fraction");
    }
    if (by_constants) {
      reject(t, "material", "c01_fraction", "with c10 (give c01)");
      m.c10 = required(t, "material", "c10", "required with c01");
      m.c01 = t.contains("c01") ? required(t, "material", "c01", "") : 0.0;
      m.bulk_modulus = required(t, "material", "bulk_modulus", "required with c10");
      check.non_negative(m.c10, "material.c10");
      check.finite(m.c01, "material.c01");
      check.require(m.c10 + m.c01 > 0, t.contains("c01") ? "material.c01" : "material.c10",
                    "c10 + c01 > 0 (the shear modulus is 2 (c10 + c01))",
                    "c10 + c01 = " + format_number(m.c10 + m.c01));
      check.positive(m.bulk_modulus, "material.bulk_modulus");
      return;
    }
    SmallStrainModuli moduli{};
    if (by_engineering) {
      reject(t, "material", "bulk_modulus", "with youngs_modulus and poisson_ratio");
      const double youngs = required(t, "material", "youngs_modulus", "required with poisson_ratio");
      const double poisson = required(t, "material", "poisson_ratio", "required with youngs_modulus");
      check.positive(youngs, "material.youngs_modulus");
      check.bound(find_case_key("material", "poisson_ratio")->bound, poisson, false, "material.poisson_ratio");
      moduli = moduli_from_youngs_poisson(youngs, poisson);
    } else {
      moduli.shear = required(t, "material", "shear_modulus", "");
      moduli.bulk = required(t, "material", "bulk_modulus", "required with shear_modulus");
      check.positive(moduli.shear, "material.shear_modulus");
      check.positive(moduli.bulk, "material.bulk_modulus");
    }
    m.c01 = fraction * moduli.shear / 2.0;
    m.c10 = moduli.shear / 2.0 - m.c01;
    m.bulk_modulus = moduli.bulk;
  }

  // A named beam ("clamped-clamped") or a frequency in rad/s.
  void read_reference_frequency(const toml::table& t, DampingSpec& d) const {
    const auto* node = t.get("reference_frequency");
    if (!node) return;
    const auto& names = find_case_key("damping", "reference_frequency")->choices;
    if (node->is_number()) {
      d.reference = ReferenceFrequency::Given;
      d.reference_frequency = number_value(*node, "damping.reference_frequency");
    } else if (node->is_string()) {
      const std::string name = choice_value(*node, "damping.reference_frequency", names);
      d.reference = static_cast<ReferenceFrequency>(std::find(names.begin(), names.end(), name) - names.begin());
    } else {
      std::string expected;
      for (const auto& name : names) expected += "\"" + name + "\", ";
      expected.resize(expected.size() - 2);
      type_error("damping.reference_frequency", *node, expected + " or a frequency in rad/s");
    }
  }

  // Relative to the case file; "" means no table.
  void read_table_path(const toml::table& t, HydroSpec& h) const {
    const auto* node = t.get("table");
    if (!node) return;
    const std::string name = string_value(*node, "hydro.table");
    h.table = name.empty() ? fs::path{} : (base_directory_ / name).lexically_normal();
  }

  void read_elements(const toml::table& t, MeshSpec& mesh) const {
    const auto* node = t.get("elements");
    if (!node) return;
    if (node->is_string()) {
      if (node->as_string()->get() != "auto") type_error("mesh.elements", *node, "an integer or \"auto\"");
      mesh.auto_elements = true;
    } else {
      mesh.elements = integer_value(*node, "mesh.elements");
    }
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
      check_unknown_keys(*t, prefix, keys_of_table("load"));
      loads.push_back(read_load(*t, prefix));
    }
    return loads;
  }

  LoadSpec read_load(const toml::table& t, const std::string& prefix) const {
    LoadSpec load;
    const auto* kind = t.get("kind");
    if (!kind) fail(origins_.of(prefix + ".kind", nullptr), "\"distributed\" or \"point\"", "nothing");
    const auto& kinds = find_case_key("load", "kind")->choices;
    load.kind = choice_value(*kind, prefix + ".kind", kinds) == kinds[0] ? LoadKind::Distributed : LoadKind::Point;
    const std::string kind_name = kinds[static_cast<std::size_t>(load.kind)];
    const auto needed = [&](std::string_view name) {
      return required(t, prefix, name, "required for a " + kind_name + " load");
    };
    const auto not_for = [&](std::string_view name) {
      if (const auto* value = t.get(name))
        fail(origins_.of(join(prefix, name), value), "no " + std::string(name) + " for a " + kind_name + " load",
             describe(*value));
    };
    if (const auto* force = t.get("force")) load.force = vec3_value(*force, prefix + ".force");
    if (load.kind == LoadKind::Distributed) {
      not_for("s");
      not_for("moment");
      if (const auto* s_from = t.get("s_from")) load.s_from = number_value(*s_from, prefix + ".s_from");
      load.s_to = needed("s_to");
    } else {
      not_for("s_from");
      not_for("s_to");
      load.s = needed("s");
      if (const auto* moment = t.get("moment")) load.moment = vec3_value(*moment, prefix + ".moment");
    }
    return load;
  }

  const Origins& origins_;
  fs::path base_directory_;
};

}  // namespace
}  // namespace case_detail

Case parse_case(const std::string& toml_text, const std::filesystem::path& source,
                const std::vector<std::string>& overrides) {
  using namespace case_detail;
  const std::string file = source.empty() ? std::string("<case>") : source.string();
  toml::table root;
  try {
    root = toml::parse(toml_text, file);
  } catch (const toml::parse_error& error) {
    const auto& begin = error.source().begin;
    throw InputError(file + ":" + std::to_string(begin.line) + ":" + std::to_string(begin.column) + ": " +
                     std::string(error.description()));
  }

  // Every key has a default, so an empty file would simulate the defaults (a
  // pipe in still water): almost surely the wrong or a truncated file.  With
  // --set keys the case is theirs, as asked.
  if (root.empty() && overrides.empty())
    throw InputError(file +
                     ": no keys (an empty or comment-only case file); set at least the keys that differ from the "
                     "defaults (docs/case-keys.md)");
  std::set<std::string> overridden;
  for (const auto& assignment : overrides) overridden.insert(apply_override(root, assignment, file));

  const Origins origins(file, &root, overridden);
  const fs::path base_directory = source.empty() ? fs::current_path() : fs::absolute(source).parent_path();
  Case c = CaseReader(origins, base_directory).read(root);
  c.source = source;
  validate_case(
      c, [&](const std::string& key) { return origins.of(key); }, true);
  return c;
}

Case read_case(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  return parse_case(read_text_file(path), path, overrides);
}

std::vector<std::string> case_keys() {
  std::vector<std::string> keys;
  for (const CaseKey& key : case_schema()) keys.push_back(key.dotted());
  return keys;
}

}  // namespace ancfit
