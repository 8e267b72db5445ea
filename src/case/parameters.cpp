#include "ancfit/case/parameters.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <stdexcept>

#include "ancfit/case/schema.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/fem/material.hpp"

namespace ancfit {
namespace {

bool hyperelastic_law(const Case& c) { return c.material.model != MaterialModel::Hookean; }

void refresh_material(Case& c) { fill_small_strain_moduli(c.material); }

double c01_fraction(const Case& c) {
  const double sum = c.material.c10 + c.material.c01;
  return sum != 0.0 ? c.material.c01 / sum : 0.0;
}

void set_shear_and_fraction(Case& c, double shear, double fraction) {
  c.material.c10 = (1.0 - fraction) * shear / 2.0;
  c.material.c01 = fraction * shear / 2.0;
}

struct Accessor {
  std::function<double(const Case&)> get;
  std::function<void(Case&, double)> set;
};

// Long by design: one entry per reparameterized key, read best side by side.
const std::map<std::string, Accessor>& accessors() {
  static const std::map<std::string, Accessor> table = [] {
    std::map<std::string, Accessor> t;
    // The plain numeric keys the schema marks as parameters; the material's
    // and the reference frequency's below keep the case consistent.
    for (const CaseKey& key : case_schema()) {
      if (!key.parameter || key.handling != KeyHandling::Generic) continue;
      t[key.dotted()] = {[&key](const Case& c) { return std::get<double>(key.get(c)); },
                         [&key](Case& c, double v) { key.set(c, v); }};
    }
    t["material.c10"] = {[](const Case& c) { return c.material.c10; },
                         [](Case& c, double v) {
                           c.material.c10 = v;
                           refresh_material(c);
                         }};
    t["material.c01"] = {[](const Case& c) { return c.material.c01; },
                         [](Case& c, double v) {
                           c.material.c01 = v;
                           refresh_material(c);
                         }};
    t["material.bulk_modulus"] = {
        [](const Case& c) {
          return hyperelastic_law(c)
                     ? c.material.bulk_modulus
                     : moduli_from_youngs_poisson(c.material.youngs_modulus, c.material.poisson_ratio).bulk;
        },
        [](Case& c, double v) {
          if (!hyperelastic_law(c))
            throw InputError(
                "material.bulk_modulus: a parameter of the hyperelastic laws; for "
                "hookean fit material.youngs_modulus / material.poisson_ratio");
          c.material.bulk_modulus = v;
          refresh_material(c);
        }};
    t["material.shear_modulus"] = {
        [](const Case& c) {
          return hyperelastic_law(c)
                     ? 2.0 * (c.material.c10 + c.material.c01)
                     : moduli_from_youngs_poisson(c.material.youngs_modulus, c.material.poisson_ratio).shear;
        },
        [](Case& c, double v) {
          if (!hyperelastic_law(c)) {
            // Hookean: keep nu, set E = 2 mu (1 + nu).
            c.material.youngs_modulus = 2.0 * v * (1.0 + c.material.poisson_ratio);
            return;
          }
          set_shear_and_fraction(c, v, c01_fraction(c));
          refresh_material(c);
        }};
    t["material.c01_fraction"] = {[](const Case& c) { return c01_fraction(c); },
                                  [](Case& c, double v) {
                                    if (c.material.model != MaterialModel::MooneyRivlin)
                                      throw InputError("material.c01_fraction: a parameter of mooney-rivlin only");
                                    set_shear_and_fraction(c, 2.0 * (c.material.c10 + c.material.c01), v);
                                    refresh_material(c);
                                  }};
    t["material.youngs_modulus"] = {[](const Case& c) { return c.material.youngs_modulus; },
                                    [](Case& c, double v) {
                                      c.material.youngs_modulus = v;
                                      if (!hyperelastic_law(c)) return;
                                      const SmallStrainModuli m =
                                          moduli_from_youngs_poisson(v, c.material.poisson_ratio);
                                      set_shear_and_fraction(c, m.shear, c01_fraction(c));
                                      c.material.bulk_modulus = m.bulk;
                                      refresh_material(c);
                                    }};
    t["material.poisson_ratio"] = {[](const Case& c) { return c.material.poisson_ratio; },
                                   [](Case& c, double v) {
                                     c.material.poisson_ratio = v;
                                     if (!hyperelastic_law(c)) return;
                                     const SmallStrainModuli m =
                                         moduli_from_youngs_poisson(c.material.youngs_modulus, v);
                                     set_shear_and_fraction(c, m.shear, c01_fraction(c));
                                     c.material.bulk_modulus = m.bulk;
                                     refresh_material(c);
                                   }};
    t["damping.reference_frequency"] = {[](const Case& c) {
                                          if (c.damping.reference != ReferenceFrequency::Given)
                                            throw InputError(
                                                "damping.reference_frequency: named (not numeric) in this case; "
                                                "give it in rad/s to fit it");
                                          return c.damping.reference_frequency;
                                        },
                                        [](Case& c, double v) {
                                          c.damping.reference = ReferenceFrequency::Given;
                                          c.damping.reference_frequency = v;
                                        }};
    for (const CaseKey& key : case_schema())
      if (key.parameter && !t.count(key.dotted()))
        throw std::logic_error("parameters: no accessor for " + key.dotted());
    return t;
  }();
  return table;
}

const Accessor& find(const std::string& path) {
  const auto& table = accessors();
  const auto it = table.find(path);
  if (it == table.end()) {
    std::string known;
    for (const auto& [name, _] : table) known += (known.empty() ? "" : ", ") + name;
    throw InputError(path + ": not a numeric case key (expected one of " + known + ")");
  }
  return it->second;
}

}  // namespace

double get_parameter(const Case& c, const std::string& path) { return find(path).get(c); }

void set_parameter(Case& c, const std::string& path, double value) { find(path).set(c, value); }

bool is_parameter(const std::string& path) { return accessors().count(path) > 0; }

const std::vector<std::string>& parameter_paths() {
  static const std::vector<std::string> paths = [] {
    std::vector<std::string> p;
    for (const auto& [name, _] : accessors()) p.push_back(name);
    return p;
  }();
  return paths;
}

std::string parameter_unit(const std::string& path) {
  const auto dot = path.rfind('.');
  const CaseKey* key =
      dot == std::string::npos ? find_case_key("", path) : find_case_key(path.substr(0, dot), path.substr(dot + 1));
  return key ? key->unit : std::string();
}

}  // namespace ancfit
