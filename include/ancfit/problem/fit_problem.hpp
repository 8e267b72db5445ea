// Calibration: the weighted least-squares problem over several tank runs
// (its solution is in fit_solve.hpp).
//
//   minimize  sum_cases weight_c sum_markers ((x_model - x) / sigma_x)^2 + (y ...)^2
//           + sum_material_tests weight_t sum_points ((P_model - P) / sigma)^2
//
// The material tests' rows (material_test.hpp) come after every case's, in
// the order of the fit file; they depend on the free material.* parameters
// of the first case only (its material is the tests' material).
//
// The free parameters are the fit file's [[parameter]] entries, one value
// when shared, one per case when per-case.  The optimizer works in
// transformed coordinates (log for transform = "log"); everything reported
// is in parameter units.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ancfit/data/tank_data.hpp"
#include "ancfit/problem/discrepancy.hpp"
#include "ancfit/problem/fit_mesh_error.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "ancfit/problem/material_test.hpp"
#include "ancfit/problem/forward_model.hpp"
#include "ancfit/general/errors.hpp"

namespace ancfit {

struct FreeParameter {
  std::string name;   // dotted case path
  int case_index;     // -1 when shared
  std::string label;  // name, or name[case] when per-case
  double initial, lower, upper;
  ParameterTransform transform;
  std::string unit;  // the case schema's ("Pa", "%"; "" for a pure number)
};

struct FitCase {
  std::string name;  // the case's own name
  double weight = 1.0;
  TankRun run;
  std::string data_hash;             // file_hash of the run's file as it was read (provenance)
  std::vector<int> parameter_index;  // global index of each of the model's parameters
  std::unique_ptr<ForwardModel> model;
  Eigen::VectorXd sigma_x, sigma_y;  // 1 when not given
  Eigen::VectorXd positions;         // each marker's s along the pipe (z, or s with match = "arc-length")
  std::string mesh_note;             // how mesh.elements = "auto" chose the mesh (empty otherwise)
  bool auto_mesh = false;            // mesh.elements = "auto" chose the mesh
  double mesh_tolerance = 0.0;       // its tolerance: sigma, or a share of the peak without sigma
};

struct FitMaterialTest {
  MaterialTestData data;
  double weight = 1.0;
  std::string data_hash;  // file_hash of the lab's file as it was read
};

// The law cannot carry a material test's stretch at the starting values
// (an input error; `ancfit compare` leaves that law out and says so).
class MaterialTestOutOfReach : public InputError {
 public:
  using InputError::InputError;
};

// The bounds and the fixed values of the discrepancy's hyperparameters
// ([discrepancy], fit_spec.hpp), resolved against the data.
struct DiscrepancyBounds {
  bool estimate_amplitude = false, estimate_length_scale = false, estimate_case_correlation = false;
  double max_amplitude = 0.0;                                 // fraction of the RMS deflection
  double length_scale_lower = 0.0, length_scale_upper = 0.0;  // m
  double max_case_correlation = 0.99;
  int estimated() const { return estimate_amplitude + estimate_length_scale + estimate_case_correlation; }
};

class FitProblem {
 public:
  explicit FitProblem(const FitSpec& spec);

  int num_parameters() const { return static_cast<int>(parameters_.size()); }
  int num_residuals() const { return num_residuals_; }
  bool sigma_given() const { return sigma_given_; }
  const std::vector<FreeParameter>& parameters() const { return parameters_; }
  const std::vector<FitCase>& cases() const { return cases_; }
  const std::vector<FitMaterialTest>& material_tests() const { return material_tests_; }
  // Rows of the material tests in the residual vector (after the cases').
  int num_material_residuals() const { return num_material_residuals_; }
  // Global indices of the parameters the material tests depend on (the free
  // material.* parameters of the first case); empty without material tests.
  const std::vector<int>& material_parameter_index() const { return material_parameter_index_; }
  const FitSpec& spec() const { return spec_; }

  // Weighted residuals of case k (2 per marker: x then y) at the global
  // parameter values p, and d r / d p (global columns) when J is not null;
  // before the discrepancy's whitening (residuals() applies it).
  // Throws SolverError / InputError when the forward solve fails.
  void case_residuals(int k, const std::vector<double>& p, Eigen::VectorXd& r, Eigen::MatrixXd* jacobian) const;
  // Weighted residuals of material test t and d r / d p (global columns).
  // Throws SolverError when the law has no equilibrium at a test's stretch.
  void material_test_residuals(int t, const std::vector<double>& p, Eigen::VectorXd& r,
                               Eigen::MatrixXd* jacobian) const;
  // The first case's material at p (the material tests').
  MaterialSpec material_at(const std::vector<double>& p) const;
  // All cases, concurrently (spec.solver.threads), then the material tests.
  void residuals(const std::vector<double>& p, Eigen::VectorXd& r, Eigen::MatrixXd* jacobian) const;
  // Model x, y of case k at the markers.
  ForwardEvaluation case_model(int k, const std::vector<double>& p) const;
  std::vector<double> case_values(int k, const std::vector<double>& p) const;
  // Every case's next forward solve starts cold (ForwardModel::reset_warm_start).
  void reset_warm_starts() const;
  // mesh.elements = "auto" decided again at p (run_fit: the optimum) for each
  // case whose mesh it chose and whose estimated error there, errors[k], is
  // over its tolerance; true when a mesh grew (the caller refits), and the
  // case's mesh_note says so.  Not while residuals are being evaluated.
  bool rechoose_auto_meshes(const std::vector<double>& p, const std::vector<CaseMeshError>& errors) const;

  // The discrepancy model (discrepancy.hpp): when on, residuals() whitens
  // the cases' rows (jointly: the cases' discrepancies are correlated), so
  // an optimizer works on residuals(), not case by case.  Its
  // hyperparameters start at the fixed values, or a quarter of the
  // amplitude's bound, the geometric mean of the length-scale bounds and
  // correlation 0 (when estimated); run_fit
  // estimates them and leaves them set here (set_discrepancy: not while
  // residuals are being evaluated).
  bool discrepancy_on() const { return spec_.discrepancy.model == DiscrepancyModel::GaussianProcess; }
  const DiscrepancyBounds& discrepancy_bounds() const { return discrepancy_bounds_; }
  const DiscrepancyLayout& discrepancy_layout() const { return discrepancy_layout_; }
  const DiscrepancyHyper& discrepancy_hyper() const { return discrepancy_hyper_; }
  void set_discrepancy(const DiscrepancyHyper& hyper) const;
  void reset_discrepancy() const;  // back to the starting values (run_fit begins so)
  // log det C of the whitening (the likelihood's term; 0 when off).
  double discrepancy_log_det() const;
  // The whitening of case k's rows alone (laid out as case_residuals'),
  // with the discrepancy of that case only: for a new run at case k's
  // markers (design_study).  No-op when off.
  void whiten_case(int k, Eigen::Ref<Eigen::MatrixXd> rows) const;

  // Transformed coordinates of the optimizer.
  double to_internal(int j, double value) const;
  double from_internal(int j, double internal) const;
  double internal_derivative(int j, double internal) const;  // d value / d internal

 private:
  void set_up_material_tests(const std::vector<Case>& bases);
  // d law_constants / d p of the material parameters (3 x their count).
  Eigen::MatrixXd material_constants_jacobian(const std::vector<double>& p) const;

  FitSpec spec_;
  std::vector<FreeParameter> parameters_;
  mutable std::vector<FitCase> cases_;  // mutable: rechoose_auto_meshes
  std::vector<FitMaterialTest> material_tests_;
  std::vector<int> material_parameter_index_;
  // True when every free material parameter is a law constant itself
  // (law_constants), so that d constants / d p is the identity.
  bool material_parameters_are_constants_ = false;
  int num_material_residuals_ = 0;
  int num_residuals_ = 0;
  bool sigma_given_ = true;
  DerivativeMethod derivatives_ = DerivativeMethod::Exact;
  DiscrepancyBounds discrepancy_bounds_;
  DiscrepancyLayout discrepancy_layout_;
  DiscrepancyHyper discrepancy_start_;
  mutable DiscrepancyHyper discrepancy_hyper_;
  mutable Whitening whitening_;
  void set_up_discrepancy();
};

}  // namespace ancfit
