// Fit files: TOML -> FitSpec, key by key as the schema declares them
// (fit_schema.cpp): each table accepts exactly its declared keys, and the
// typed readers below take a key's default, bound and choices from its
// declaration.  What depends on more than one key (bounds against each
// other, the backend's algorithms, "only with model = ...") is checked here.
#include "ancfit/problem/fit_spec.hpp"

#include <limits>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "ancfit/case/parameters.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/problem/fit_schema.hpp"
#include "case/messages.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

class Reader {
 public:
  explicit Reader(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& what) const {
    fail_at(node && node->source().begin ? node->source().begin.line : 0, key, what);
  }

  [[noreturn]] void fail_at(std::size_t line, const std::string& key, const std::string& what) const {
    std::ostringstream m;
    m << file_.string();
    if (line > 0) m << ":" << line;
    m << ": " << key << ": " << what;
    throw InputError(m.str());
  }

  // Every key of `table` is one the schema declares for `schema_table`; the
  // message suggests the closest within two edits, as the case reader does,
  // else lists them.
  void only(const toml::table& table, std::string_view schema_table, const std::string& prefix) const {
    const std::vector<std::string>& names = fit_key_names(schema_table);
    for (const auto& [key, node] : table) {
      if (case_detail::contains(names, key.str())) continue;
      std::vector<std::string> candidates;
      std::string list;
      for (const auto& name : names) {
        candidates.push_back(prefix + name);
        list += (list.empty() ? "" : ", ") + name;
      }
      const std::string dotted = prefix + std::string(key.str());
      std::string hint = case_detail::suggestion(dotted, candidates);
      if (hint.empty()) hint = " (expected one of " + list + ")";
      // The key's own line is better than its value's (a table's value
      // starts at its first entry).
      const std::size_t line = key.source().begin.line > 0 ? key.source().begin.line
                               : node.source().begin       ? node.source().begin.line
                                                           : 0;
      fail_at(line, dotted, "unknown key" + hint);
    }
  }

  // The sub-table `name` of the root, checked for unknown keys; an absent
  // one reads as empty, so that every key takes its declared default.
  const toml::table& table(const toml::table& root, const std::string& name) const {
    static const toml::table empty;
    const toml::node* node = root.get(name);
    if (!node) return empty;
    const toml::table* t = node->as_table();
    if (!t) fail(node, name, "expected a table");
    only(*t, name, name + ".");
    return *t;
  }

  // The array of tables `name` (null: absent and not required); each table
  // is checked for unknown keys as it is read (`entry`).
  const toml::array* tables(const toml::table& root, const std::string& name) const {
    const FitTable* declared = find_fit_table(name);
    if (!declared || !declared->repeatable) throw std::logic_error("fit schema: no table [[" + name + "]]");
    const toml::node* node = root.get(name);
    if (!node && !declared->required) return nullptr;
    const toml::array* array = node ? node->as_array() : nullptr;
    if (!array || array->empty()) {
      if (declared->required) fail(&root, name, "expected at least one [[" + name + "]]");
      fail(node, name, "expected [[" + name + "]] tables");
    }
    return array;
  }

  const toml::table& entry(const toml::array& array, std::size_t i, const std::string& name) const {
    const toml::table* t = array[i].as_table();
    if (!t) fail(&array[i], name + "." + std::to_string(i), "expected a table");
    only(*t, name, name + "." + std::to_string(i) + ".");
    return *t;
  }

  // A number: the declared default when absent (required or none: missing),
  // within the declared bound.
  double number(const toml::table& t, const FitKey& key, const std::string& prefix) const {
    if (const auto v = optional_number(t, key, prefix)) return *v;
    if (key.default_value) return std::get<double>(*key.default_value);
    fail(&t, prefix + key.name, "missing (expected a number)");
  }

  // The same without the default: nothing when absent.
  std::optional<double> optional_number(const toml::table& t, const FitKey& key, const std::string& prefix) const {
    const toml::node* node = t.get(key.name);
    if (!node) return std::nullopt;
    const std::string path = prefix + key.name;
    if (auto v = node->value<double>(); v && (node->is_floating_point() || node->is_integer())) {
      if (!std::isfinite(*v)) fail(node, path, "expected a finite number, got " + case_detail::describe(*node));
      if (!key.bound.admits(*v))
        fail(node, path, "expected " + key.bound.expected() + key.bound_note + ", got " + format_number(*v));
      return *v;
    }
    fail(node, path, "expected a number, got " + case_detail::describe(*node));
  }

  // `fallback`: the default when the declaration cannot give it (the
  // name's file stem).
  std::string text(const toml::table& t, const FitKey& key, const std::string& prefix,
                   std::optional<std::string> fallback = {}) const {
    const toml::node* node = t.get(key.name);
    const std::string path = prefix + key.name;
    if (!node) {
      if (fallback) return *fallback;
      if (key.default_value) return std::get<std::string>(*key.default_value);
      fail(&t, path, "missing (expected a string)");
    }
    if (auto v = node->value<std::string>(); v && node->is_string()) return *v;
    fail(node, path, "expected a string, got " + case_detail::describe(*node));
  }

  // The index of the given (or default) value in the declared choices, in
  // the order of the enum they spell.
  std::size_t choice(const toml::table& t, const FitKey& key, const std::string& prefix) const {
    const std::string value = choice_in(t, key, prefix, key.choices);
    return static_cast<std::size_t>(std::find(key.choices.begin(), key.choices.end(), value) - key.choices.begin());
  }

  // A choice among `choices` (a part of the declared ones), the first the
  // default unless the declaration has one among them.
  std::string choice_in(const toml::table& t, const FitKey& key, const std::string& prefix,
                        const std::vector<std::string>& choices) const {
    std::string fallback = choices.front();
    if (key.default_value && case_detail::contains(choices, std::get<std::string>(*key.default_value)))
      fallback = std::get<std::string>(*key.default_value);
    const std::string value = text(t, key, prefix, fallback);
    if (!case_detail::contains(choices, value)) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "\"" : ", \"") + c + "\"";
      fail(t.get(key.name), prefix + key.name, "expected one of " + list + ", got \"" + value + "\"");
    }
    return value;
  }

  int integer(const toml::table& t, const FitKey& key, const std::string& prefix) const {
    const toml::node* node = t.get(key.name);
    if (!node) return std::get<int>(key.default_value.value());
    const std::string path = prefix + key.name;
    if (!node->is_integer()) fail(node, path, "expected an integer, got " + case_detail::describe(*node));
    const int64_t v = *node->value<int64_t>();
    // Beyond an int even when the bound has no upper end (2147483648 starts
    // would wrap to a negative int and silently run none).
    if (!key.bound.admits(static_cast<double>(v)) || v > std::numeric_limits<int>::max() ||
        v < std::numeric_limits<int>::min())
      fail(node, path, "expected " + key.bound.expected() + ", got " + std::to_string(v));
    return static_cast<int>(v);
  }

  bool boolean(const toml::table& t, const FitKey& key, const std::string& prefix) const {
    const toml::node* node = t.get(key.name);
    if (!node) return std::get<bool>(key.default_value.value());
    if (!node->is_boolean())
      fail(node, prefix + key.name, "expected true or false, got " + case_detail::describe(*node));
    return *node->value<bool>();
  }

  fs::path existing_file(const toml::table& t, const FitKey& key, const std::string& prefix) const {
    const fs::path relative = text(t, key, prefix);
    const fs::path resolved = (file_.parent_path() / relative).lexically_normal();
    const std::string path = prefix + key.name;
    std::error_code error;
    if (fs::is_directory(resolved, error))
      fail(t.get(key.name), path, "expected a file, got the directory " + resolved.string());
    if (!fs::is_regular_file(resolved, error)) fail(t.get(key.name), path, "no such file: " + resolved.string());
    return fs::absolute(resolved);
  }

  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
};

// The enum a Choice key's value spells (its choices are in the enum's order).
template <class Enum>
Enum choice(const Reader& r, const toml::table& t, const FitKey& key, const std::string& prefix) {
  return static_cast<Enum>(r.choice(t, key, prefix));
}

// The [[case]] tables: case file, tank run, weight, --set overrides.
void read_cases(const Reader& r, const toml::table& root, FitSpec& spec) {
  const auto key = [](const char* name) -> const FitKey& { return fit_key("case", name); };
  const toml::array& cases = *r.tables(root, "case");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string prefix = "case." + std::to_string(i) + ".";
    const toml::table& t = r.entry(cases, i, "case");
    FitCaseSpec c;
    c.file = r.existing_file(t, key("file"), prefix);
    c.data = r.existing_file(t, key("data"), prefix);
    c.weight = r.number(t, key("weight"), prefix);
    c.check_metadata = r.boolean(t, key("check_metadata"), prefix);
    // By hand: an array of strings.
    if (const toml::node* set = t.get(key("set").name)) {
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
  const auto key = [](const char* name) -> const FitKey& { return fit_key("parameter", name); };
  p.prior = choice<ParameterPrior>(r, t, key("prior"), prefix);
  if (p.prior == ParameterPrior::Uniform) {
    for (const char* name : {"prior_mean", "prior_sd"})
      if (t.get(key(name).name))
        r.fail(t.get(name), prefix + name, "only with prior = \"normal\" (the uniform prior has no parameters)");
    return;
  }
  p.prior_mean = r.number(t, key("prior_mean"), prefix);
  p.prior_sd = r.number(t, key("prior_sd"), prefix);
}

// The [[parameter]] tables: name, initial value, bounds, scope, transform.
void read_parameters(const Reader& r, const toml::table& root, FitSpec& spec) {
  const auto key = [](const char* name) -> const FitKey& { return fit_key("parameter", name); };
  const toml::array& parameters = *r.tables(root, "parameter");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const std::string prefix = "parameter." + std::to_string(i) + ".";
    const toml::table& t = r.entry(parameters, i, "parameter");
    FitParameterSpec p;
    // By hand: a numeric key of the case schema, each once.
    p.name = r.text(t, key("name"), prefix);
    if (!is_parameter(p.name)) {
      std::string known;
      for (const auto& k : parameter_paths()) known += (known.empty() ? "" : ", ") + k;
      r.fail(t.get("name"), prefix + "name",
             "\"" + p.name + "\" is not a numeric case key (expected one of " + known + ")");
    }
    if (!seen.insert(p.name).second) r.fail(t.get("name"), prefix + "name", "\"" + p.name + "\" given twice");
    p.initial = r.number(t, key("initial"), prefix);
    p.lower = r.number(t, key("lower"), prefix);
    p.upper = r.number(t, key("upper"), prefix);
    if (!(p.lower < p.upper)) r.fail(t.get("upper"), prefix + "upper", "expected upper > lower");
    if (!(p.initial >= p.lower && p.initial <= p.upper))
      r.fail(t.get("initial"), prefix + "initial", "expected lower <= initial <= upper");
    p.scope = choice<ParameterScope>(r, t, key("scope"), prefix);
    p.transform = choice<ParameterTransform>(r, t, key("transform"), prefix);
    if (p.transform == ParameterTransform::Log && !(p.lower > 0.0))
      r.fail(t.get("lower"), prefix + "lower", "expected lower > 0 with transform = \"log\"");
    read_prior(r, t, prefix, p);
    spec.parameters.push_back(p);
  }
}

// The [[material_test]] tables (optional): data file, weight, kind.
void read_material_tests(const Reader& r, const toml::table& root, FitSpec& spec) {
  const auto key = [](const char* name) -> const FitKey& { return fit_key("material_test", name); };
  const toml::array* tests = r.tables(root, "material_test");
  if (!tests) return;
  for (std::size_t i = 0; i < tests->size(); ++i) {
    const std::string prefix = "material_test." + std::to_string(i) + ".";
    const toml::table& t = r.entry(*tests, i, "material_test");
    FitMaterialTestSpec m;
    m.data = r.existing_file(t, key("data"), prefix);
    m.weight = r.number(t, key("weight"), prefix);
    // No default: the data file's kind, else uniaxial (material_test.hpp).
    if (t.get(key("kind").name)) m.kind = choice<HomogeneousTest>(r, t, key("kind"), prefix);
    spec.material_tests.push_back(std::move(m));
  }
}

// The [solver] table (optional: every key has a default).
void read_solver(const Reader& r, const toml::table& root, FitSpec& spec) {
  const auto key = [](const char* name) -> const FitKey& { return fit_key("solver", name); };
  const std::string prefix = "solver.";
  const toml::table& t = r.table(root, "solver");
  FitSolverSpec& s = spec.solver;
  s.backend = choice<FitBackend>(r, t, key("backend"), prefix);
  // By hand: the algorithms of the backend.
  if (s.backend == FitBackend::Ceres)
    s.trust_region = r.choice_in(t, key("algorithm"), prefix, ceres_algorithms()) == "dogleg"
                         ? TrustRegion::Dogleg
                         : TrustRegion::LevenbergMarquardt;
  else
    s.nlopt_algorithm = r.choice_in(t, key("algorithm"), prefix, nlopt_algorithms());
  s.local_algorithm = key("local_algorithm").choices[r.choice(t, key("local_algorithm"), prefix)];
  s.jacobian = choice<DerivativeMethod>(r, t, key("jacobian"), prefix);
  s.multistart = r.integer(t, key("multistart"), prefix);
  s.seed = static_cast<unsigned>(r.integer(t, key("seed"), prefix));
  s.loss = choice<RobustLoss>(r, t, key("loss"), prefix);
  s.loss_scale = r.number(t, key("loss_scale"), prefix);
  s.max_iterations = r.integer(t, key("max_iterations"), prefix);
  s.threads = r.integer(t, key("threads"), prefix);
  s.match = choice<MatchBy>(r, t, key("match"), prefix);
}

// The [adequacy] table (optional): the lack-of-fit verdict's level.
void read_adequacy(const Reader& r, const toml::table& root, FitSpec& spec) {
  const toml::table& t = r.table(root, "adequacy");
  spec.adequacy.level = r.number(t, fit_key("adequacy", "level"), "adequacy.");
}

// The [discrepancy] table (optional).
void read_discrepancy(const Reader& r, const toml::table& root, FitSpec& spec) {
  const auto key = [](const char* name) -> const FitKey& { return fit_key("discrepancy", name); };
  const std::string prefix = "discrepancy.";
  const toml::table& t = r.table(root, "discrepancy");
  FitDiscrepancySpec& d = spec.discrepancy;
  d.model = choice<DiscrepancyModel>(r, t, key("model"), prefix);
  d.kernel = choice<DiscrepancyKernel>(r, t, key("kernel"), prefix);
  d.amplitude = r.optional_number(t, key("amplitude"), prefix);
  d.length_scale = r.optional_number(t, key("length_scale"), prefix);
  // By hand: a number or "estimated".
  if (const toml::node* c = t.get(key("case_correlation").name); c && c->is_string()) {
    if (*c->value<std::string>() != "estimated")
      r.fail(c, "discrepancy.case_correlation", "expected a number in [0, 0.99] or \"estimated\"");
    d.estimate_case_correlation = true;
  } else {
    d.case_correlation = r.number(t, key("case_correlation"), prefix);
  }
  d.length_scale_lower = r.optional_number(t, key("length_scale_lower"), prefix);
  d.length_scale_upper = r.optional_number(t, key("length_scale_upper"), prefix);
  d.max_amplitude = r.number(t, key("max_amplitude"), prefix);
  if (d.length_scale_lower && d.length_scale_upper && !(*d.length_scale_lower < *d.length_scale_upper))
    r.fail(t.get("length_scale_upper"), "discrepancy.length_scale_upper",
           "expected length_scale_upper > length_scale_lower");
  if (d.amplitude && *d.amplitude > d.max_amplitude)
    r.fail(t.get("amplitude"), "discrepancy.amplitude", "expected amplitude <= max_amplitude");
  if (d.model == DiscrepancyModel::None)
    for (const auto& [name, value] : t)
      if (name.str() != "model") r.fail(&value, "discrepancy." + std::string(name.str()), "only with model = \"gp\"");
}

}  // namespace

FitSpec read_fit_spec(const fs::path& path) {
  Reader r(path);
  toml::table root;
  try {
    root = toml::parse_file(path.string());
  } catch (const toml::parse_error& error) {
    std::ostringstream m;
    m << path.string() << ":" << error.source().begin.line << ":" << error.source().begin.column << ": "
      << error.description();
    throw InputError(m.str());
  } catch (const std::exception&) {
    throw InputError(path.string() + ": cannot open");
  }
  r.only(root, "", "");
  FitSpec spec;
  spec.source = fs::absolute(path);
  spec.name = r.text(root, fit_key("", "name"), "", path.stem().string());
  read_cases(r, root, spec);
  read_parameters(r, root, spec);
  read_material_tests(r, root, spec);
  read_solver(r, root, spec);
  read_adequacy(r, root, spec);
  read_discrepancy(r, root, spec);
  return spec;
}

// The spellings are the schema's choices, in the order of the enums.
const char* to_string(FitBackend backend) {
  return fit_key("solver", "backend").choices.at(static_cast<std::size_t>(backend)).c_str();
}

const char* to_string(RobustLoss loss) {
  return fit_key("solver", "loss").choices.at(static_cast<std::size_t>(loss)).c_str();
}

const char* to_string(DerivativeMethod method) {
  return fit_key("solver", "jacobian").choices.at(static_cast<std::size_t>(method)).c_str();
}

std::string algorithm_name(const FitSolverSpec& solver) {
  if (solver.backend == FitBackend::Nlopt) return solver.nlopt_algorithm;
  return ceres_algorithms().at(static_cast<std::size_t>(solver.trust_region));
}

}  // namespace ancfit
