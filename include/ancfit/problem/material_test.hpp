// Material-test data beside the tank runs (docs/calibration.md
// "Material-test data"): a lab's uniaxial (tension and compression) or
// equibiaxial test of the pipe's material, fitted jointly with the tank
// runs through the shared material parameters.
//
// File: CSV with the columns stretch, nominal_stress, sigma (stretch
// dimensionless > 0, the nominal (first Piola-Kirchhoff) stress in Pa per
// reference area, sigma its standard uncertainty in Pa > 0); '#' lines are
// comments or "# key = value" metadata.  The test is uniaxial unless the fit
// file's `kind` or the file's "# kind = equibiaxial" says otherwise (both
// given and different: an error).
//
// Residual of point i: sqrt(weight) (P_model(stretch_i) - P_i) / sigma_i,
// P_model from homogeneous_stress (fem/homogeneous_stress.hpp).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/fem/homogeneous_stress.hpp"

namespace ancfit {

// homogeneous_stress of the law a case names (fem/ takes its constants).
inline HomogeneousStress homogeneous_stress(const MaterialSpec& material, HomogeneousTest test, double stretch) {
  return homogeneous_stress(material.model, law_constants(material), test, stretch);
}

struct MaterialTestPoint {
  double stretch = 1.0;
  double nominal_stress = 0.0;  // Pa
  double sigma = 1.0;           // Pa
  int line = 0;                 // in the file
};

struct MaterialTestData {
  std::filesystem::path source;
  HomogeneousTest test = HomogeneousTest::Uniaxial;
  std::vector<MaterialTestPoint> points;
  std::vector<std::pair<std::string, std::string>> metadata;  // "# key = value", in order
};

// `kind`: the fit file's, when it gives one.  Throws InputError
// "<file>:<line>: ..." for a missing file, a bad header, a non-number, a
// stretch or sigma <= 0, no rows, or a kind that disagrees with the fit file.
MaterialTestData read_material_test(const std::filesystem::path& path,
                                    std::optional<HomogeneousTest> kind = std::nullopt);
// Written atomically, numbers exactly ("%.17g"), with its metadata.
void write_material_test(const MaterialTestData& data, const std::filesystem::path& path);

// A synthetic test of `material`: P at each stretch plus Gaussian noise of
// sd sigma_i = relative_noise * max(|P_i|, 0.05 max_j |P_j|) (the floor
// keeps sigma > 0 at stretch 1, where P = 0), drawn with SplitMix64(seed) (general/random.hpp).
MaterialTestData synthesize_material_test(const MaterialSpec& material, HomogeneousTest test,
                                          const std::vector<double>& stretches, double relative_noise, unsigned seed);

// Weighted residuals of `data` at `material` and, when `d_residual` is not
// null, their derivatives with respect to law_constants(material) (n x 3).
// Throws SolverError when the law has no free-stretch equilibrium at a point.
void material_test_residuals(const MaterialTestData& data, double weight, const MaterialSpec& material,
                             Eigen::VectorXd& residual, Eigen::MatrixXd* d_residual);

}  // namespace ancfit
