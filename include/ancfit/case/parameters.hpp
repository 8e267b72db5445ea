// Numeric case keys addressed by dotted path, for fitting and sweeps.
//
// Any numeric key of a case can be read and set: pipe.*, material.*,
// damping.ratio, damping.reference_frequency (when numeric),
// environment.*, drive.rpm, bottom_reaction.nr_percent, hydro.fx/fy/fz_scale,
// hydro.added_mass_coefficient, hydro.tangential_drag,
// hydro.table_reference_speed.  Physical reparameterizations of the
// hyperelastic laws: material.shear_modulus (= 2 (c10 + c01), keeping the
// c01 fraction) and material.c01_fraction (= c01 / (c10 + c01), keeping the
// shear modulus); material.youngs_modulus and material.poisson_ratio of a
// hyperelastic law keep the c01 fraction.  After every set the material's
// derived constants are made consistent again.
#pragma once

#include <string>
#include <vector>

#include "ancfit/case/case.hpp"

namespace ancfit {

// Throws InputError "<path>: not a numeric case key (expected one of ...)".
double get_parameter(const Case& c, const std::string& path);
void set_parameter(Case& c, const std::string& path, double value);
// True when `path` names a settable numeric key.
bool is_parameter(const std::string& path);
const std::vector<std::string>& parameter_paths();
// The unit of a numeric key as the case schema gives it ("Pa", "%", "m/s";
// "" for a pure number or an unknown path).
std::string parameter_unit(const std::string& path);

}  // namespace ancfit
