#include "ancfit/case/parameters.hpp"

#include <algorithm>
#include <functional>
#include <map>

#include "ancfit/general/errors.hpp"
#include "ancfit/fem/material.hpp"

namespace ancfit {
namespace {

bool hyperelastic(const Case& c) { return c.material.model != MaterialModel::Hookean; }

// Keeps youngs_modulus / poisson_ratio of a hyperelastic law equal to its
// small-strain values, as read_case does.
void refresh_material(Case& c) {
  if (!hyperelastic(c)) return;
  const SmallStrainModuli m =
      moduli_from_shear_bulk(2.0 * (c.material.c10 + c.material.c01), c.material.bulk_modulus);
  c.material.youngs_modulus = m.youngs;
  c.material.poisson_ratio = m.poisson;
}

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


template <typename Member>
Accessor plain(Member member) {
  return {[member](const Case& c) { return member(const_cast<Case&>(c)); },
          [member](Case& c, double v) { member(c) = v; }};
}

const std::map<std::string, Accessor>& accessors() {
  static const std::map<std::string, Accessor> table = [] {
    std::map<std::string, Accessor> t;
    t["pipe.length"] = plain([](Case& c) -> double& { return c.pipe.length; });
    t["pipe.outer_diameter"] = plain([](Case& c) -> double& { return c.pipe.outer_diameter; });
    t["pipe.inner_diameter"] = plain([](Case& c) -> double& { return c.pipe.inner_diameter; });
    t["pipe.density"] = plain([](Case& c) -> double& { return c.pipe.density; });
    t["material.c10"] = {[](const Case& c) { return c.material.c10; },
                         [](Case& c, double v) { c.material.c10 = v; refresh_material(c); }};
    t["material.c01"] = {[](const Case& c) { return c.material.c01; },
                         [](Case& c, double v) { c.material.c01 = v; refresh_material(c); }};
    t["material.bulk_modulus"] = {
        [](const Case& c) { return hyperelastic(c) ? c.material.bulk_modulus
                                                   : moduli_from_youngs_poisson(c.material.youngs_modulus, c.material.poisson_ratio).bulk; },
        [](Case& c, double v) {
          if (!hyperelastic(c))
            throw InputError("material.bulk_modulus: a parameter of the hyperelastic laws; for "
                             "hookean fit material.youngs_modulus / material.poisson_ratio");
          c.material.bulk_modulus = v;
          refresh_material(c);
        }};
    t["material.shear_modulus"] = {
        [](const Case& c) {
          return hyperelastic(c) ? 2.0 * (c.material.c10 + c.material.c01)
                                 : moduli_from_youngs_poisson(c.material.youngs_modulus, c.material.poisson_ratio).shear;
        },
        [](Case& c, double v) {
          if (!hyperelastic(c)) {
            // Hookean: keep nu, set E = 2 mu (1 + nu).
            c.material.youngs_modulus = 2.0 * v * (1.0 + c.material.poisson_ratio);
            return;
          }
          set_shear_and_fraction(c, v, c01_fraction(c));
          refresh_material(c);
        }};
    t["material.c01_fraction"] = {
        [](const Case& c) { return c01_fraction(c); },
        [](Case& c, double v) {
          if (c.material.model != MaterialModel::MooneyRivlin)
            throw InputError("material.c01_fraction: a parameter of mooney-rivlin only");
          set_shear_and_fraction(c, 2.0 * (c.material.c10 + c.material.c01), v);
          refresh_material(c);
        }};
    t["material.youngs_modulus"] = {
        [](const Case& c) { return c.material.youngs_modulus; },
        [](Case& c, double v) {
          c.material.youngs_modulus = v;
          if (!hyperelastic(c)) return;
          const SmallStrainModuli m = moduli_from_youngs_poisson(v, c.material.poisson_ratio);
          set_shear_and_fraction(c, m.shear, c01_fraction(c));
          c.material.bulk_modulus = m.bulk;
          refresh_material(c);
        }};
    t["material.poisson_ratio"] = {
        [](const Case& c) { return c.material.poisson_ratio; },
        [](Case& c, double v) {
          c.material.poisson_ratio = v;
          if (!hyperelastic(c)) return;
          const SmallStrainModuli m = moduli_from_youngs_poisson(c.material.youngs_modulus, v);
          set_shear_and_fraction(c, m.shear, c01_fraction(c));
          c.material.bulk_modulus = m.bulk;
          refresh_material(c);
        }};
    t["damping.ratio"] = plain([](Case& c) -> double& { return c.damping.ratio; });
    t["damping.reference_frequency"] = {
        [](const Case& c) {
          if (c.damping.reference != ReferenceFrequency::Given)
            throw InputError("damping.reference_frequency: named (not numeric) in this case; "
                             "give it in rad/s to fit it");
          return c.damping.reference_frequency;
        },
        [](Case& c, double v) {
          c.damping.reference = ReferenceFrequency::Given;
          c.damping.reference_frequency = v;
        }};
    t["environment.gravity"] = plain([](Case& c) -> double& { return c.environment.gravity; });
    t["environment.water_density"] = plain([](Case& c) -> double& { return c.environment.water_density; });
    t["environment.current_speed"] = plain([](Case& c) -> double& { return c.environment.current_speed; });
    t["environment.length_in_air"] = plain([](Case& c) -> double& { return c.environment.length_in_air; });
    t["drive.rpm"] = plain([](Case& c) -> double& { return c.drive.rpm; });
    t["bottom_reaction.nr_percent"] = plain([](Case& c) -> double& { return c.bottom_reaction.nr_percent; });
    t["hydro.fx_scale"] = plain([](Case& c) -> double& { return c.hydro.fx_scale; });
    t["hydro.fy_scale"] = plain([](Case& c) -> double& { return c.hydro.fy_scale; });
    t["hydro.fz_scale"] = plain([](Case& c) -> double& { return c.hydro.fz_scale; });
    t["hydro.added_mass_coefficient"] = plain([](Case& c) -> double& { return c.hydro.added_mass_coefficient; });
    t["hydro.tangential_drag"] = plain([](Case& c) -> double& { return c.hydro.tangential_drag; });
    t["hydro.table_reference_speed"] = plain([](Case& c) -> double& { return c.hydro.table_reference_speed; });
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

}  // namespace ancfit
