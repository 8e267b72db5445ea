#include "ancfit/problem/fit_spec.hpp"

#include <limits>
#include <toml++/toml.h>

#include <cmath>
#include <set>
#include <sstream>

#include "ancfit/general/errors.hpp"
#include "ancfit/case/parameters.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

class Reader {
 public:
  explicit Reader(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::node* node, const std::string& key,
                         const std::string& what) const {
    std::ostringstream m;
    m << file_.string();
    if (node && node->source().begin) m << ":" << node->source().begin.line;
    m << ": " << key << ": " << what;
    throw InputError(m.str());
  }

  void only(const toml::table& table, const std::set<std::string>& allowed,
            const std::string& prefix) const {
    for (const auto& [key, node] : table) {
      const std::string name(key.str());
      if (!allowed.count(name)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(&node, prefix + name, "unknown key (expected one of " + list + ")");
      }
    }
  }

  double number(const toml::table& t, const std::string& key, const std::string& path,
                std::optional<double> fallback = {}) const {
    const toml::node* node = t.get(key);
    if (!node) {
      if (fallback) return *fallback;
      fail(&t, path, "missing (expected a number)");
    }
    if (auto v = node->value<double>(); v && (node->is_floating_point() || node->is_integer())) {
      if (!std::isfinite(*v)) fail(node, path, "expected a finite number");
      return *v;
    }
    fail(node, path, "expected a number");
  }

  std::string text(const toml::table& t, const std::string& key, const std::string& path,
                   std::optional<std::string> fallback = {}) const {
    const toml::node* node = t.get(key);
    if (!node) {
      if (fallback) return *fallback;
      fail(&t, path, "missing (expected a string)");
    }
    if (auto v = node->value<std::string>(); v && node->is_string()) return *v;
    fail(node, path, "expected a string");
  }

  std::string choice(const toml::table& t, const std::string& key, const std::string& path,
                     const std::string& fallback, const std::set<std::string>& choices) const {
    const std::string value = text(t, key, path, fallback);
    if (!choices.count(value)) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
      fail(t.get(key), path, "expected one of " + list + ", got \"" + value + "\"");
    }
    return value;
  }

  // `maximum`: what a run can do (2147483648 starts would wrap to a negative
  // int and silently run none).
  int integer(const toml::table& t, const std::string& key, const std::string& path, int fallback,
              int minimum, int maximum = std::numeric_limits<int>::max()) const {
    const toml::node* node = t.get(key);
    if (!node) return fallback;
    if (!node->is_integer()) fail(node, path, "expected an integer");
    const int64_t v = *node->value<int64_t>();
    if (v < minimum || v > maximum)
      fail(node, path,
           (maximum == std::numeric_limits<int>::max()
                ? "expected an integer >= " + std::to_string(minimum)
                : "expected an integer in [" + std::to_string(minimum) + ", " +
                      std::to_string(maximum) + "]") +
               ", got " + std::to_string(v));
    return static_cast<int>(v);
  }

  bool boolean(const toml::table& t, const std::string& key, const std::string& path, bool fallback) const {
    const toml::node* node = t.get(key);
    if (!node) return fallback;
    if (!node->is_boolean()) fail(node, path, "expected true or false");
    return *node->value<bool>();
  }

  fs::path existing_file(const toml::table& t, const std::string& key, const std::string& path) const {
    const fs::path relative = text(t, key, path);
    const fs::path resolved = (file_.parent_path() / relative).lexically_normal();
    std::error_code error;
    if (fs::is_directory(resolved, error))
      fail(t.get(key), path, "expected a file, got the directory " + resolved.string());
    if (!fs::is_regular_file(resolved, error))
      fail(t.get(key), path, "no such file: " + resolved.string());
    return fs::absolute(resolved);
  }

  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
};

// The [[case]] tables: case file, tank run, weight, --set overrides.
void read_cases(const Reader& r, const toml::table& root, FitSpec& spec) {
  const toml::array* cases = root["case"].as_array();
  if (!cases || cases->empty()) r.fail(&root, "case", "expected at least one [[case]]");
  for (std::size_t i = 0; i < cases->size(); ++i) {
    const std::string prefix = "case." + std::to_string(i) + ".";
    const toml::table* t = (*cases)[i].as_table();
    if (!t) r.fail(&(*cases)[i], "case." + std::to_string(i), "expected a table");
    r.only(*t, {"file", "data", "weight", "set", "check_metadata"}, prefix);
    FitCaseSpec c;
    c.file = r.existing_file(*t, "file", prefix + "file");
    c.data = r.existing_file(*t, "data", prefix + "data");
    c.weight = r.number(*t, "weight", prefix + "weight", 1.0);
    if (!(c.weight > 0.0)) r.fail(t->get("weight"), prefix + "weight", "expected a number > 0");
    c.check_metadata = r.boolean(*t, "check_metadata", prefix + "check_metadata", true);
    if (const toml::node* set = t->get("set")) {
      const toml::array* list = set->as_array();
      if (!list) r.fail(set, prefix + "set", "expected an array of \"key=value\" strings");
      for (const auto& item : *list) {
        if (!item.is_string()) r.fail(&item, prefix + "set", "expected \"key=value\" strings");
        c.overrides.push_back(*item.value<std::string>());
      }
    }
    spec.cases.push_back(std::move(c));
  }
}

// The prior of `ancfit posterior`: uniform within the bounds, or
// prior = "normal" with prior_mean and prior_sd (both required then, and
// only then).
void read_prior(const Reader& r, const toml::table& t, const std::string& prefix, FitParameterSpec& p) {
  p.prior = r.choice(t, "prior", prefix + "prior", "uniform", {"uniform", "normal"}) == "normal"
                ? ParameterPrior::Normal
                : ParameterPrior::Uniform;
  if (p.prior == ParameterPrior::Uniform) {
    for (const char* key : {"prior_mean", "prior_sd"})
      if (t.get(key))
        r.fail(t.get(key), prefix + key, "only with prior = \"normal\" (the uniform prior has no parameters)");
    return;
  }
  p.prior_mean = r.number(t, "prior_mean", prefix + "prior_mean");
  p.prior_sd = r.number(t, "prior_sd", prefix + "prior_sd");
  if (!(p.prior_sd > 0.0)) r.fail(t.get("prior_sd"), prefix + "prior_sd", "expected a number > 0");
}

// The [[parameter]] tables: name, initial value, bounds, scope, transform.
void read_parameters(const Reader& r, const toml::table& root, FitSpec& spec) {
  const toml::array* parameters = root["parameter"].as_array();
  if (!parameters || parameters->empty())
    r.fail(&root, "parameter", "expected at least one [[parameter]]");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < parameters->size(); ++i) {
    const std::string prefix = "parameter." + std::to_string(i) + ".";
    const toml::table* t = (*parameters)[i].as_table();
    if (!t) r.fail(&(*parameters)[i], "parameter." + std::to_string(i), "expected a table");
    r.only(*t, {"name", "initial", "lower", "upper", "scope", "transform", "prior", "prior_mean", "prior_sd"},
           prefix);
    FitParameterSpec p;
    p.name = r.text(*t, "name", prefix + "name");
    if (!is_parameter(p.name)) {
      std::string known;
      for (const auto& k : parameter_paths()) known += (known.empty() ? "" : ", ") + k;
      r.fail(t->get("name"), prefix + "name",
             "\"" + p.name + "\" is not a numeric case key (expected one of " + known + ")");
    }
    if (!seen.insert(p.name).second) r.fail(t->get("name"), prefix + "name", "\"" + p.name + "\" given twice");
    p.initial = r.number(*t, "initial", prefix + "initial");
    p.lower = r.number(*t, "lower", prefix + "lower");
    p.upper = r.number(*t, "upper", prefix + "upper");
    if (!(p.lower < p.upper))
      r.fail(t->get("upper"), prefix + "upper", "expected upper > lower");
    if (!(p.initial >= p.lower && p.initial <= p.upper))
      r.fail(t->get("initial"), prefix + "initial", "expected lower <= initial <= upper");
    p.scope = r.choice(*t, "scope", prefix + "scope", "shared", {"shared", "per-case"}) == "shared"
                  ? ParameterScope::Shared
                  : ParameterScope::PerCase;
    p.transform = r.choice(*t, "transform", prefix + "transform", "none", {"none", "log"}) == "log"
                      ? ParameterTransform::Log
                      : ParameterTransform::None;
    if (p.transform == ParameterTransform::Log && !(p.lower > 0.0))
      r.fail(t->get("lower"), prefix + "lower", "expected lower > 0 with transform = \"log\"");
    read_prior(r, *t, prefix, p);
    spec.parameters.push_back(p);
  }
}

// The [[material_test]] tables (optional): data file, weight, kind.
void read_material_tests(const Reader& r, const toml::table& root, FitSpec& spec) {
  const toml::node* node = root.get("material_test");
  if (!node) return;
  const toml::array* tests = node->as_array();
  if (!tests || tests->empty()) r.fail(node, "material_test", "expected [[material_test]] tables");
  for (std::size_t i = 0; i < tests->size(); ++i) {
    const std::string prefix = "material_test." + std::to_string(i) + ".";
    const toml::table* t = (*tests)[i].as_table();
    if (!t) r.fail(&(*tests)[i], "material_test." + std::to_string(i), "expected a table");
    r.only(*t, {"data", "weight", "kind"}, prefix);
    FitMaterialTestSpec m;
    m.data = r.existing_file(*t, "data", prefix + "data");
    m.weight = r.number(*t, "weight", prefix + "weight", 1.0);
    if (!(m.weight > 0.0)) r.fail(t->get("weight"), prefix + "weight", "expected a number > 0");
    if (t->get("kind"))
      m.kind = r.choice(*t, "kind", prefix + "kind", "uniaxial", {"uniaxial", "equibiaxial"}) == "uniaxial"
                   ? HomogeneousTest::Uniaxial
                   : HomogeneousTest::Equibiaxial;
    spec.material_tests.push_back(std::move(m));
  }
}

// The [solver] table (optional: every key has a default).
void read_solver(const Reader& r, const toml::table& root, FitSpec& spec) {
  const toml::node* node = root.get("solver");
  if (!node) return;
  const toml::table* t = node->as_table();
  if (!t) r.fail(node, "solver", "expected a table");
  r.only(*t, {"backend", "algorithm", "local_algorithm", "jacobian", "multistart", "seed", "loss",
              "loss_scale", "max_iterations", "threads", "match"},
         "solver.");
  FitSolverSpec& s = spec.solver;
  s.backend = r.choice(*t, "backend", "solver.backend", "ceres", {"ceres", "nlopt"}) == "ceres"
                  ? FitBackend::Ceres
                  : FitBackend::Nlopt;
  const std::set<std::string> nlopt_algorithms = {
      "LN_BOBYQA", "LN_SBPLX",   "LN_NELDERMEAD", "LN_COBYLA", "GN_DIRECT_L",
      "GN_CRS2_LM", "GN_ISRES", "G_MLSL_LDS",    "LD_LBFGS",  "LD_SLSQP"};
  if (s.backend == FitBackend::Ceres)
    s.trust_region = r.choice(*t, "algorithm", "solver.algorithm", "levenberg-marquardt",
                              {"levenberg-marquardt", "dogleg"}) == "dogleg"
                         ? TrustRegion::Dogleg
                         : TrustRegion::LevenbergMarquardt;
  else
    s.nlopt_algorithm = r.choice(*t, "algorithm", "solver.algorithm", "LN_BOBYQA", nlopt_algorithms);
  s.local_algorithm = r.choice(*t, "local_algorithm", "solver.local_algorithm", "LN_BOBYQA",
                               {"LN_BOBYQA", "LN_SBPLX", "LN_NELDERMEAD", "LN_COBYLA", "LD_LBFGS",
                                "LD_SLSQP"});
  s.jacobian = r.choice(*t, "jacobian", "solver.jacobian", "exact", {"exact", "central"}) == "central"
                   ? DerivativeMethod::Central
                   : DerivativeMethod::Exact;
  // Each start is a whole fit: 10000 are days of the demo's.
  s.multistart = r.integer(*t, "multistart", "solver.multistart", 0, 0, 10000);
  s.seed = static_cast<unsigned>(r.integer(*t, "seed", "solver.seed", 1, 0));
  const std::string loss = r.choice(*t, "loss", "solver.loss", "none", {"none", "huber", "cauchy"});
  s.loss = loss == "huber" ? RobustLoss::Huber : loss == "cauchy" ? RobustLoss::Cauchy : RobustLoss::None;
  s.loss_scale = r.number(*t, "loss_scale", "solver.loss_scale", 0.0);
  if (s.loss_scale < 0.0) r.fail(t->get("loss_scale"), "solver.loss_scale", "expected a number >= 0");
  s.max_iterations = r.integer(*t, "max_iterations", "solver.max_iterations", 100, 1, 1000000);
  s.threads = r.integer(*t, "threads", "solver.threads", 2, 1, 1024);
  s.match = r.choice(*t, "match", "solver.match", "depth", {"depth", "arc-length"}) == "depth"
                ? MatchBy::Depth
                : MatchBy::ArcLength;
}

// The [adequacy] table (optional): the lack-of-fit verdict's level.
void read_adequacy(const Reader& r, const toml::table& root, FitSpec& spec) {
  const toml::node* node = root.get("adequacy");
  if (!node) return;
  const toml::table* t = node->as_table();
  if (!t) r.fail(node, "adequacy", "expected a table");
  r.only(*t, {"level"}, "adequacy.");
  spec.adequacy.level = r.number(*t, "level", "adequacy.level", 1e-3);
  if (!(spec.adequacy.level > 0.0 && spec.adequacy.level < 0.5))
    r.fail(t->get("level"), "adequacy.level", "expected a number in (0, 0.5): the false alarm rate of the verdict");
}

// The [discrepancy] table (optional).
void read_discrepancy(const Reader& r, const toml::table& root, FitSpec& spec) {
  const toml::node* node = root.get("discrepancy");
  if (!node) return;
  const toml::table* t = node->as_table();
  if (!t) r.fail(node, "discrepancy", "expected a table");
  r.only(*t, {"model", "kernel", "amplitude", "length_scale", "case_correlation", "max_amplitude",
              "length_scale_lower", "length_scale_upper"},
         "discrepancy.");
  FitDiscrepancySpec& d = spec.discrepancy;
  d.model = r.choice(*t, "model", "discrepancy.model", "none", {"none", "gp"}) == "gp" ? DiscrepancyModel::GaussianProcess
                                                                                       : DiscrepancyModel::None;
  d.kernel = r.choice(*t, "kernel", "discrepancy.kernel", "matern52", {"matern52", "squared-exponential"}) ==
                     "matern52"
                 ? DiscrepancyKernel::Matern52
                 : DiscrepancyKernel::SquaredExponential;
  const auto bounded = [&](const char* key, double lo, double hi, bool lo_open,
                           const char* expected) -> std::optional<double> {
    if (!t->get(key)) return std::nullopt;
    const double v = r.number(*t, key, std::string("discrepancy.") + key);
    if (!((lo_open ? v > lo : v >= lo) && v <= hi)) r.fail(t->get(key), std::string("discrepancy.") + key, expected);
    return v;
  };
  const double inf = std::numeric_limits<double>::infinity();
  d.amplitude = bounded("amplitude", 0.0, 1.0, false, "expected a number in [0, 1] (a fraction of the RMS deflection)");
  d.length_scale = bounded("length_scale", 0.0, inf, true, "expected a number > 0 (m)");
  if (const toml::node* c = t->get("case_correlation"); c && c->is_string()) {
    if (*c->value<std::string>() != "estimated")
      r.fail(c, "discrepancy.case_correlation", "expected a number in [0, 0.99] or \"estimated\"");
    d.estimate_case_correlation = true;
  } else {
    d.case_correlation = bounded("case_correlation", 0.0, 0.99, false, "expected a number in [0, 0.99] or \"estimated\"")
                             .value_or(kDefaultCaseCorrelation);
  }
  d.length_scale_lower = bounded("length_scale_lower", 0.0, inf, true, "expected a number > 0 (m)");
  d.length_scale_upper = bounded("length_scale_upper", 0.0, inf, true, "expected a number > 0 (m)");
  d.max_amplitude = bounded("max_amplitude", 0.0, 1.0, true,
                            "expected a number in (0, 1]: a discrepancy as large as the profile explains the data "
                            "without the model")
                        .value_or(0.25);
  if (d.length_scale_lower && d.length_scale_upper && !(*d.length_scale_lower < *d.length_scale_upper))
    r.fail(t->get("length_scale_upper"), "discrepancy.length_scale_upper",
           "expected length_scale_upper > length_scale_lower");
  if (d.amplitude && *d.amplitude > d.max_amplitude)
    r.fail(t->get("amplitude"), "discrepancy.amplitude", "expected amplitude <= max_amplitude");
  if (d.model == DiscrepancyModel::None)
    for (const auto& [key, value] : *t)
      if (key.str() != "model") r.fail(&value, "discrepancy." + std::string(key.str()), "only with model = \"gp\"");
}

}  // namespace

FitSpec read_fit_spec(const fs::path& path) {
  Reader r(path);
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& error) {
    std::ostringstream m;
    m << path.string() << ":" << error.source().begin.line << ":" << error.source().begin.column
      << ": " << error.description();
    throw InputError(m.str());
  } catch (const std::exception&) {
    throw InputError(path.string() + ": cannot open");
  }
  r.only(root, {"name", "case", "parameter", "material_test", "solver", "adequacy", "discrepancy"}, "");
  FitSpec spec;
  spec.source = fs::absolute(path);
  spec.name = r.text(root, "name", "name", path.stem().string());
  read_cases(r, root, spec);
  read_parameters(r, root, spec);
  read_material_tests(r, root, spec);
  read_solver(r, root, spec);
  read_adequacy(r, root, spec);
  read_discrepancy(r, root, spec);
  return spec;
}

const char* to_string(FitBackend backend) { return backend == FitBackend::Ceres ? "ceres" : "nlopt"; }

const char* to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::Huber:
      return "huber";
    case RobustLoss::Cauchy:
      return "cauchy";
    case RobustLoss::None:
      break;
  }
  return "none";
}

const char* to_string(DerivativeMethod method) { return method == DerivativeMethod::Central ? "central" : "exact"; }

std::string algorithm_name(const FitSolverSpec& solver) {
  if (solver.backend == FitBackend::Nlopt) return solver.nlopt_algorithm;
  return solver.trust_region == TrustRegion::Dogleg ? "dogleg" : "levenberg-marquardt";
}

}  // namespace ancfit
