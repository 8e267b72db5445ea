// The least-squares problem of a fit (fit_problem.hpp): free parameters,
// tank runs and their forward models, weighted residuals and Jacobians.
#include "ancfit/problem/fit_problem.hpp"

#include <algorithm>
#include <cmath>
#include <future>
#include <sstream>

#include "ancfit/case/case_io.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/file_hash.hpp"
#include "ancfit/general/parallel.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/problem/fit_mesh_error.hpp"
#include "ancfit/solvers/simulate.hpp"

namespace ancfit {

namespace {

// Global parameters: shared ones once, per-case ones once per case.
std::vector<FreeParameter> free_parameters(const FitSpec& spec, const std::vector<Case>& bases) {
  std::vector<FreeParameter> parameters;
  for (const FitParameterSpec& p : spec.parameters) {
    if (p.scope == ParameterScope::Shared) {
      parameters.push_back({p.name, -1, p.name, p.initial, p.lower, p.upper, p.transform, parameter_unit(p.name)});
    } else {
      for (std::size_t k = 0; k < spec.cases.size(); ++k)
        parameters.push_back({p.name, static_cast<int>(k), p.name + "[" + bases[k].name + "]", p.initial, p.lower,
                              p.upper, p.transform, parameter_unit(p.name)});
    }
  }
  return parameters;
}

// Case k of the fit: its tank run, the markers to match, sigma (1 when the
// run gives none) and the forward model over the case's own parameters.
FitCase make_fit_case(const FitSpec& spec, std::size_t k, const Case& base,
                      const std::vector<FreeParameter>& parameters) {
  FitCase fc;
  fc.name = base.name;
  fc.weight = spec.cases[k].weight;
  fc.run = read_tank_run(spec.cases[k].data);
  fc.data_hash = file_hash(spec.cases[k].data);
  std::vector<std::string> names;
  for (std::size_t j = 0; j < parameters.size(); ++j) {
    const FreeParameter& p = parameters[j];
    if (p.case_index < 0 || p.case_index == static_cast<int>(k)) {
      names.push_back(p.name);
      fc.parameter_index.push_back(static_cast<int>(j));
    }
  }
  check_tank_run_geometry(fc.run, base.environment.length_in_air, base.pipe.length, static_cast<int>(names.size()));
  if (spec.cases[k].check_metadata) check_tank_run_metadata(fc.run, base, spec.cases[k].file, names);
  std::vector<MarkerLocation> markers;
  const Eigen::Index m = static_cast<Eigen::Index>(fc.run.markers.size());
  fc.sigma_x = Eigen::VectorXd::Ones(m);
  fc.sigma_y = Eigen::VectorXd::Ones(m);
  const bool sigma = fc.run.has_sigma();
  for (Eigen::Index i = 0; i < m; ++i) {
    const TankMarker& tm = fc.run.markers[i];
    MarkerLocation location{tm.z, {}};
    if (spec.solver.match == MatchBy::ArcLength) {
      if (!tm.s)
        throw InputError(fc.run.source.string() + ":" + std::to_string(tm.line) +
                         ": s: missing; solver.match = \"arc-length\" needs an s column");
      location.s = tm.s;
    }
    markers.push_back(location);
    if (sigma) fc.sigma_x(i) = *tm.sigma_x, fc.sigma_y(i) = *tm.sigma_y;
  }
  fc.positions.resize(m);
  for (Eigen::Index i = 0; i < m; ++i)
    fc.positions(i) = spec.solver.match == MatchBy::ArcLength ? *fc.run.markers[i].s : fc.run.markers[i].z;
  fc.model = std::make_unique<ForwardModel>(base, names, markers);
  return fc;
}

// The largest lateral deflection of the case's data: the unit of
// mesh.tolerance in a fit without sigma.
double data_peak(const FitCase& fc) {
  double peak = 0.0;
  for (const TankMarker& tm : fc.run.markers) peak = std::max(peak, std::hypot(tm.x, tm.y));
  return std::max(peak, 1e-12);
}

// mesh.tolerance of an "auto" case: sigma at every marker (default 0.1) or,
// without sigma in the data, a share of the data's peak deflection
// (simulate's rule, default 1e-4).
double auto_mesh_tolerance(const Case& base, bool sigma_given) {
  if (base.mesh.tolerance > 0.0) return base.mesh.tolerance;
  return sigma_given ? kDefaultFitMeshTolerance : kDefaultMeshTolerance;
}

// mesh.elements = "auto": the mesh at `values` (the case's parameters, in
// its model's order) whose estimated error is under fc.mesh_tolerance.
int choose_auto_mesh(const FitCase& fc, const std::vector<double>& values, bool sigma_given) {
  Eigen::VectorXd scale_x = fc.sigma_x, scale_y = fc.sigma_y;
  if (!sigma_given) scale_x.setConstant(data_peak(fc)), scale_y = scale_x;
  return choose_fit_mesh(fc.model->case_at(values), fc.model->force_table(), fc.model->markers(), scale_x, scale_y,
                         fc.mesh_tolerance);
}

void use_mesh(FitCase& fc, int elements) {
  Case base = fc.model->base();
  base.mesh.elements = elements;
  base.mesh.auto_elements = false;
  fc.model = std::make_unique<ForwardModel>(base, fc.model->parameters(), fc.model->markers(), fc.model->force_table());
}

std::vector<double> values_of(const FitCase& fc, const std::vector<double>& p) {
  std::vector<double> values;
  for (int j : fc.parameter_index) values.push_back(p[j]);
  return values;
}

}  // namespace

FitProblem::FitProblem(const FitSpec& spec) : spec_(spec) {
  derivatives_ = spec.solver.jacobian;
  std::vector<Case> bases;
  for (const FitCaseSpec& cs : spec.cases) {
    bases.push_back(read_case(cs.file, cs.overrides));
    if (cs.material) {
      bases.back().material = *cs.material;
      validate(bases.back(), cs.file.string());
    }
  }
  parameters_ = free_parameters(spec, bases);
  bool any_sigma = false, all_sigma = true;
  for (std::size_t k = 0; k < spec.cases.size(); ++k) {
    FitCase fc = make_fit_case(spec, k, bases[k], parameters_);
    const bool sigma = fc.run.has_sigma();
    any_sigma |= sigma;
    all_sigma &= sigma;
    num_residuals_ += 2 * static_cast<int>(fc.run.markers.size());
    cases_.push_back(std::move(fc));
  }
  if (any_sigma && !all_sigma)
    throw InputError(spec.source.string() +
                     ": case: some tank runs give sigma_x/sigma_y and "
                     "others do not; give them for all runs or none");
  sigma_given_ = all_sigma;
  if (!spec.material_tests.empty()) set_up_material_tests(bases);
  num_residuals_ += num_material_residuals_;
  if (num_residuals_ < num_parameters())
    throw InputError(spec.source.string() + ": fewer data (" + std::to_string(num_residuals_) +
                     ") than free parameters (" + std::to_string(num_parameters()) + ")");
  if (discrepancy_on()) set_up_discrepancy();
  // After the cheap checks: the automatic mesh solves the model many times.
  std::vector<double> initial;
  for (const FreeParameter& parameter : parameters_) initial.push_back(parameter.initial);
  for (FitCase& fc : cases_) {
    if (!fc.model->base().mesh.auto_elements) continue;
    fc.auto_mesh = true;
    fc.mesh_tolerance = auto_mesh_tolerance(fc.model->base(), sigma_given_);
    const int elements = choose_auto_mesh(fc, values_of(fc, initial), sigma_given_);
    use_mesh(fc, elements);
    std::ostringstream note;
    note << "mesh.elements = \"auto\": " << elements << " elements (estimated error under " << fc.mesh_tolerance
         << (sigma_given_ ? " sigma at every marker" : " of the data's peak") << " at the starting values)";
    fc.mesh_note = note.str();
  }
}

bool FitProblem::rechoose_auto_meshes(const std::vector<double>& p, const std::vector<CaseMeshError>& errors) const {
  bool changed = false;
  for (std::size_t k = 0; k < cases_.size() && k < errors.size(); ++k) {
    FitCase& fc = cases_[k];
    const CaseMeshError& error = errors[k];
    // Fits without sigma compare max_m with the tolerance's share of the peak.
    const double measured = sigma_given_ ? error.max_sigma : error.max_m / data_peak(fc);
    if (!fc.auto_mesh || !error.estimated() || !(measured > fc.mesh_tolerance)) continue;
    const int elements = choose_auto_mesh(fc, values_of(fc, p), sigma_given_);
    if (elements <= fc.model->base().mesh.elements) continue;
    std::ostringstream note;
    note.precision(3);
    note << "; at the optimum " << error.elements << " elements gave " << measured
         << (sigma_given_ ? " sigma" : " of the peak") << ", so the fit was repeated on " << elements
         << " elements, chosen there";
    fc.mesh_note += note.str();
    use_mesh(fc, elements);
    changed = true;
  }
  return changed;
}

// The markers of every case in one list, the hyperparameters' bounds from
// the data, and their starting values.
void FitProblem::set_up_discrepancy() {
  const FitDiscrepancySpec& d = spec_.discrepancy;
  const std::string where_text = spec_.source.string() + ": discrepancy: ";
  if (!sigma_given_)
    throw InputError(where_text +
                     "model = \"gp\" needs sigma_x, sigma_y in the tank runs (the discrepancy "
                     "is told from the noise by their size)");
  // The cases are whitened together: a case weight would scale rows that
  // the whitening then mixes across cases, and a robust loss would act on
  // the whitened sum, not on a marker: neither means what it says.
  for (std::size_t k = 0; k < spec_.cases.size(); ++k)
    if (spec_.cases[k].weight != 1.0)
      throw InputError(where_text + "model = \"gp\" needs case.weight = 1 (case." + std::to_string(k) + ".weight is " +
                       std::to_string(spec_.cases[k].weight) + "): the cases' discrepancies are whitened together");
  if (spec_.solver.loss != RobustLoss::None)
    throw InputError(where_text + "model = \"gp\" needs solver.loss = \"none\" (got \"" + to_string(spec_.solver.loss) +
                     "\"): a robust loss on whitened residuals does not down-weight a marker");
  DiscrepancyLayout& layout = discrepancy_layout_;
  layout.kernel = d.kernel;
  double squares_x = 0.0, squares_y = 0.0, span = 0.0;
  std::vector<double> spacings, position, sigma_x, sigma_y;
  Eigen::Index row = 0;
  for (int k = 0; k < static_cast<int>(cases_.size()); ++k) {
    const FitCase& fc = cases_[k];
    std::vector<Eigen::Index> order(static_cast<std::size_t>(fc.positions.size()));
    for (Eigen::Index i = 0; i < fc.positions.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](Eigen::Index a, Eigen::Index b) { return fc.positions(a) < fc.positions(b); });
    for (std::size_t i = 0; i < order.size(); ++i) {
      const Eigen::Index m = order[i];
      layout.case_of.push_back(k);
      layout.marker.push_back(m);
      layout.row.push_back(row + 2 * m);
      position.push_back(fc.positions(m));
      sigma_x.push_back(fc.sigma_x(m));
      sigma_y.push_back(fc.sigma_y(m));
      squares_x += fc.run.markers[m].x * fc.run.markers[m].x;
      squares_y += fc.run.markers[m].y * fc.run.markers[m].y;
      if (i > 0) spacings.push_back(fc.positions(m) - fc.positions(order[i - 1]));
    }
    if (order.size() > 1) span = std::max(span, fc.positions(order.back()) - fc.positions(order.front()));
    row += 2 * fc.positions.size();
  }
  if (spacings.empty() || !(span > 0.0))
    throw InputError(where_text + "model = \"gp\" needs at least two markers at different positions in a run");
  layout.position = Eigen::Map<Eigen::VectorXd>(position.data(), static_cast<Eigen::Index>(position.size()));
  layout.sigma_x = Eigen::Map<Eigen::VectorXd>(sigma_x.data(), static_cast<Eigen::Index>(sigma_x.size()));
  layout.sigma_y = Eigen::Map<Eigen::VectorXd>(sigma_y.data(), static_cast<Eigen::Index>(sigma_y.size()));
  layout.scale_x = std::sqrt(squares_x / static_cast<double>(layout.size()));
  layout.scale_y = std::sqrt(squares_y / static_cast<double>(layout.size()));
  std::nth_element(spacings.begin(), spacings.begin() + spacings.size() / 2, spacings.end());
  const double median_spacing = spacings[spacings.size() / 2];
  DiscrepancyBounds& b = discrepancy_bounds_;
  b.max_amplitude = d.max_amplitude;
  b.length_scale_lower = d.length_scale_lower.value_or(std::max(2.0 * median_spacing, 1e-6));
  b.length_scale_upper = d.length_scale_upper.value_or(std::max(span, 2.0 * b.length_scale_lower));
  if (!(b.length_scale_lower < b.length_scale_upper))
    throw InputError(where_text + "length_scale_lower (" + std::to_string(b.length_scale_lower) +
                     " m) must be below length_scale_upper (" + std::to_string(b.length_scale_upper) + " m)");
  b.estimate_amplitude = !d.amplitude;
  b.estimate_length_scale = !d.length_scale;
  b.estimate_case_correlation = d.estimate_case_correlation && cases_.size() > 1;
  DiscrepancyHyper start;
  // A quarter of the bound: the first fit is then already generalized
  // least squares near the usual estimate, and one refit often settles it.
  start.amplitude = d.amplitude.value_or(0.25 * b.max_amplitude);
  start.length_scale = d.length_scale.value_or(std::sqrt(b.length_scale_lower * b.length_scale_upper));
  start.case_correlation = d.estimate_case_correlation ? 0.0 : d.case_correlation;
  discrepancy_start_ = start;
  set_discrepancy(start);
}

void FitProblem::set_discrepancy(const DiscrepancyHyper& hyper) const {
  discrepancy_hyper_ = hyper;
  whitening_ = make_whitening(discrepancy_layout_, hyper);
}

void FitProblem::reset_discrepancy() const {
  if (discrepancy_on()) set_discrepancy(discrepancy_start_);
}

double FitProblem::discrepancy_log_det() const { return discrepancy_on() ? whitening_.log_det : 0.0; }

void FitProblem::whiten_case(int k, Eigen::Ref<Eigen::MatrixXd> rows) const {
  if (!discrepancy_on()) return;
  DiscrepancyLayout own;
  own.kernel = discrepancy_layout_.kernel;
  own.scale_x = discrepancy_layout_.scale_x;
  own.scale_y = discrepancy_layout_.scale_y;
  std::vector<double> position, sigma_x, sigma_y;
  for (std::size_t i = 0; i < discrepancy_layout_.size(); ++i) {
    if (discrepancy_layout_.case_of[i] != k) continue;
    own.case_of.push_back(0);
    own.marker.push_back(discrepancy_layout_.marker[i]);
    own.row.push_back(2 * discrepancy_layout_.marker[i]);  // rows of case k alone
    position.push_back(discrepancy_layout_.position(static_cast<Eigen::Index>(i)));
    sigma_x.push_back(discrepancy_layout_.sigma_x(static_cast<Eigen::Index>(i)));
    sigma_y.push_back(discrepancy_layout_.sigma_y(static_cast<Eigen::Index>(i)));
  }
  own.position = Eigen::Map<Eigen::VectorXd>(position.data(), static_cast<Eigen::Index>(position.size()));
  own.sigma_x = Eigen::Map<Eigen::VectorXd>(sigma_x.data(), static_cast<Eigen::Index>(sigma_x.size()));
  own.sigma_y = Eigen::Map<Eigen::VectorXd>(sigma_y.data(), static_cast<Eigen::Index>(sigma_y.size()));
  apply_whitening(own, make_whitening(own, discrepancy_hyper_), rows);
}

void FitProblem::set_up_material_tests(const std::vector<Case>& bases) {
  const std::string where_text = spec_.source.string() + ": material_test: ";
  // One material for the tank runs and the lab test: the first case's.
  for (std::size_t k = 1; k < bases.size(); ++k)
    if (bases[k].material.model != bases[0].material.model)
      throw InputError(where_text + "the cases' material laws differ (case '" + bases[0].name + "' is " +
                       to_string(bases[0].material.model) + ", case '" + bases[k].name + "' is " +
                       to_string(bases[k].material.model) +
                       "); a material test is fitted with one material, the first case's");
  if (!sigma_given_)
    throw InputError(where_text +
                     "the tank runs give no sigma_x/sigma_y; the material test's sigma "
                     "weighs it against the tank runs, so they need theirs (or fit without the material test)");
  const bool hookean = bases[0].material.model == MaterialModel::Hookean;
  bool constants_only = true;
  for (int j : cases_[0].parameter_index) {
    const std::string& name = parameters_[j].name;
    if (name.rfind("material.", 0) != 0) continue;
    material_parameter_index_.push_back(j);
    constants_only &= hookean ? (name == "material.youngs_modulus" || name == "material.poisson_ratio")
                              : (name == "material.c10" || name == "material.c01" || name == "material.bulk_modulus");
  }
  if (material_parameter_index_.empty())
    throw InputError(where_text +
                     "no free material parameter (expected a [[parameter]] named "
                     "material.*, e.g. material.c10); a material test informs only the material");
  material_parameters_are_constants_ = constants_only;
  for (const FitMaterialTestSpec& ms : spec_.material_tests) {
    material_tests_.push_back({read_material_test(ms.data, ms.kind), ms.weight, file_hash(ms.data)});
    num_material_residuals_ += static_cast<int>(material_tests_.back().data.points.size());
  }
  // A law that cannot carry a test's stretch at the starting values (St.
  // Venant-Kirchhoff beyond its largest stretch) is a fit file the fit
  // cannot start from: say so now, not as "every start failed".
  std::vector<double> initial;
  for (const FreeParameter& fp : parameters_) initial.push_back(fp.initial);
  for (int t = 0; t < static_cast<int>(material_tests_.size()); ++t) {
    Eigen::VectorXd r;
    try {
      material_test_residuals(t, initial, r, nullptr);
    } catch (const SolverError& error) {
      throw MaterialTestOutOfReach(where_text + error.what() +
                                   ", at the starting values; the law cannot describe this test");
    }
  }
}

MaterialSpec FitProblem::material_at(const std::vector<double>& p) const {
  return cases_[0].model->case_at(case_values(0, p)).material;
}

Eigen::MatrixXd FitProblem::material_constants_jacobian(const std::vector<double>& p) const {
  const int m = static_cast<int>(material_parameter_index_.size());
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(3, m);
  const bool hookean = cases_[0].model->base().material.model == MaterialModel::Hookean;
  if (material_parameters_are_constants_) {
    // Each parameter is one of the law's constants: a unit column.
    for (int i = 0; i < m; ++i) {
      const std::string& name = parameters_[material_parameter_index_[i]].name;
      const int row = hookean ? (name == "material.youngs_modulus" ? 0 : 1)
                              : (name == "material.c10"   ? 0
                                 : name == "material.c01" ? 1
                                                          : 2);
      d(row, i) = 1.0;
    }
    return d;
  }
  // Reparameterizations (shear_modulus, c01_fraction, a hyperelastic law's
  // youngs_modulus/poisson_ratio, in the fit file's order of setting): the
  // constants are closed-form functions of the values, no solve; central
  // differences of them are exact for the affine ones (shear_modulus,
  // c01_fraction); for the others, with a step 1e-6 of the value, about
  // 1e-10 relative (round-off eps/1e-6; truncation 1e-12).
  std::vector<double> values = case_values(0, p);
  const std::vector<int>& local_of = cases_[0].parameter_index;
  for (int i = 0; i < m; ++i) {
    const int j = material_parameter_index_[i];
    const std::size_t local =
        static_cast<std::size_t>(std::find(local_of.begin(), local_of.end(), j) - local_of.begin());
    const double v = values[local];
    // Relative to the value (the bounds' range only at 0): a range-sized
    // step (1e-6 of [1e6, 1e10] Pa at 5e7) costs accuracy and can leave the
    // law's domain (poisson_ratio near 0.5).
    const double h = 1e-6 * (v != 0.0 ? std::abs(v) : parameters_[j].upper - parameters_[j].lower);
    values[local] = v + h;
    const std::array<double, 3> plus = law_constants(cases_[0].model->case_at(values).material);
    values[local] = v - h;
    const std::array<double, 3> minus = law_constants(cases_[0].model->case_at(values).material);
    values[local] = v;
    for (int c = 0; c < 3; ++c) d(c, i) = (plus[c] - minus[c]) / (2.0 * h);
  }
  return d;
}

void FitProblem::material_test_residuals(int t, const std::vector<double>& p, Eigen::VectorXd& r,
                                         Eigen::MatrixXd* jacobian) const {
  const FitMaterialTest& test = material_tests_[t];
  Eigen::MatrixXd d_constants;
  ancfit::material_test_residuals(test.data, test.weight, material_at(p), r, jacobian ? &d_constants : nullptr);
  if (!jacobian) return;
  jacobian->setZero(r.size(), num_parameters());
  const Eigen::MatrixXd chain = material_constants_jacobian(p);
  for (std::size_t i = 0; i < material_parameter_index_.size(); ++i)
    jacobian->col(material_parameter_index_[i]) = d_constants * chain.col(static_cast<Eigen::Index>(i));
}

std::vector<double> FitProblem::case_values(int k, const std::vector<double>& p) const {
  std::vector<double> values;
  for (int j : cases_[k].parameter_index) values.push_back(p[j]);
  return values;
}

ForwardEvaluation FitProblem::case_model(int k, const std::vector<double>& p) const {
  return cases_[k].model->evaluate(case_values(k, p), false);
}

void FitProblem::case_residuals(int k, const std::vector<double>& p, Eigen::VectorXd& r,
                                Eigen::MatrixXd* jacobian) const {
  const FitCase& fc = cases_[k];
  const ForwardEvaluation eval = fc.model->evaluate(case_values(k, p), jacobian != nullptr, derivatives_);
  const Eigen::Index m = eval.x.size();
  const double root_weight = std::sqrt(fc.weight);
  r.resize(2 * m);
  if (jacobian) jacobian->setZero(2 * m, num_parameters());
  for (Eigen::Index i = 0; i < m; ++i) {
    const TankMarker& tm = fc.run.markers[i];
    r(2 * i) = root_weight * (eval.x(i) - tm.x) / fc.sigma_x(i);
    r(2 * i + 1) = root_weight * (eval.y(i) - tm.y) / fc.sigma_y(i);
    if (!jacobian) continue;
    for (std::size_t local = 0; local < fc.parameter_index.size(); ++local) {
      const int j = fc.parameter_index[local];
      (*jacobian)(2 * i, j) = root_weight * eval.dx_dp(i, local) / fc.sigma_x(i);
      (*jacobian)(2 * i + 1, j) = root_weight * eval.dy_dp(i, local) / fc.sigma_y(i);
    }
  }
}

void FitProblem::residuals(const std::vector<double>& p, Eigen::VectorXd& r, Eigen::MatrixXd* jacobian) const {
  const int n_cases = static_cast<int>(cases_.size());
  std::vector<Eigen::VectorXd> parts(n_cases);
  std::vector<Eigen::MatrixXd> jacobians(n_cases);
  std::vector<std::exception_ptr> errors(n_cases);
  // Every case runs (an error is kept by case, not thrown at once) so that
  // the one reported is the first case's that failed, whatever the threads.
  parallel_for(n_cases, spec_.solver.threads, [&](int, int k) {
    try {
      case_residuals(k, p, parts[k], jacobian ? &jacobians[k] : nullptr);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  r.resize(num_residuals_);
  if (jacobian) jacobian->resize(num_residuals_, num_parameters());
  Eigen::Index row = 0;
  for (int k = 0; k < n_cases; ++k) {
    r.segment(row, parts[k].size()) = parts[k];
    if (jacobian) jacobian->middleRows(row, parts[k].size()) = jacobians[k];
    row += parts[k].size();
  }
  if (discrepancy_on()) {
    apply_whitening(discrepancy_layout_, whitening_, Eigen::Map<Eigen::MatrixXd>(r.data(), r.size(), 1));
    if (jacobian) apply_whitening(discrepancy_layout_, whitening_, *jacobian);
  }
  // The material tests: closed forms, microseconds; after the cases' rows.
  for (int t = 0; t < static_cast<int>(material_tests_.size()); ++t) {
    Eigen::VectorXd part;
    Eigen::MatrixXd part_jacobian;
    material_test_residuals(t, p, part, jacobian ? &part_jacobian : nullptr);
    r.segment(row, part.size()) = part;
    if (jacobian) jacobian->middleRows(row, part.size()) = part_jacobian;
    row += part.size();
  }
}

double FitProblem::to_internal(int j, double value) const {
  return parameters_[j].transform == ParameterTransform::Log ? std::log(value) : value;
}
double FitProblem::from_internal(int j, double internal) const {
  return parameters_[j].transform == ParameterTransform::Log ? std::exp(internal) : internal;
}
double FitProblem::internal_derivative(int j, double internal) const {
  return parameters_[j].transform == ParameterTransform::Log ? std::exp(internal) : 1.0;
}

void FitProblem::reset_warm_starts() const {
  for (const FitCase& fc : cases_) fc.model->reset_warm_start();
}

}  // namespace ancfit
