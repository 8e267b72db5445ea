// The declaration of every fit-file key (include/ancfit/problem/fit_schema.hpp).
// Add a key here, read it in fit_spec.cpp, and the reader accepts it and
// docs/fit-keys.md follows (regenerate it with
// `ancfit check --fit-keys > docs/fit-keys.md`; a test compares them).
#include "ancfit/problem/fit_schema.hpp"

#include <map>
#include <stdexcept>
#include <utility>

#include "ancfit/general/format.hpp"

namespace ancfit {
namespace {

using namespace bounds;

using Get = std::function<KeyValue(const FitSpec&)>;

// The spelling of a Choice key's enum value.
template <class Enum>
Get choice_of(std::vector<std::string> choices, std::function<Enum(const FitSpec&)> field) {
  return [choices = std::move(choices), field](const FitSpec& spec) -> KeyValue {
    return choices.at(static_cast<std::size_t>(field(spec)));
  };
}

// Keys are added table by table, in the order of the reference.
struct Builder : KeyListBuilder<FitKey> {
  FitKey& required(std::string name, KeyType type, std::string unit, std::string doc, Get get) {
    FitKey& key =
        add(std::move(name), type, std::move(unit), type == KeyType::Number ? finite : KeyBound{}, std::move(doc));
    key.required = true;
    key.get = std::move(get);
    return key;
  }
  // A number with a default; `fallback` empty: optional without one (then
  // `default_text` says what happens).
  FitKey& number(std::string name, std::string unit, KeyBound bound, std::optional<double> fallback, std::string doc,
                 Get get = {}) {
    FitKey& key = add(std::move(name), KeyType::Number, std::move(unit), bound, std::move(doc));
    if (fallback) key.default_value = *fallback;
    key.get = std::move(get);
    return key;
  }
  FitKey& integer(std::string name, KeyBound bound, int fallback, std::string doc, Get get) {
    FitKey& key = add(std::move(name), KeyType::Integer, "", bound, std::move(doc));
    key.default_value = fallback;
    key.get = std::move(get);
    return key;
  }
  FitKey& boolean(std::string name, bool fallback, std::string doc, Get get) {
    FitKey& key = add(std::move(name), KeyType::Boolean, "", {}, std::move(doc));
    key.default_value = fallback;
    key.get = std::move(get);
    return key;
  }
  // A choice defaulting to its first value (the enum's first) unless the
  // declaration says otherwise.
  template <class Enum>
  FitKey& choice(std::string name, std::vector<std::string> choices, std::string doc,
                 std::function<Enum(const FitSpec&)> field) {
    FitKey& key = add(std::move(name), KeyType::Choice, "", {}, std::move(doc));
    key.choices = std::move(choices);
    key.default_value = key.choices.front();
    if (field) key.get = choice_of<Enum>(key.choices, field);
    return key;
  }
};

// The first entry of a repeatable table.
const FitCaseSpec& first_case(const FitSpec& s) { return s.cases.at(0); }
const FitParameterSpec& first_parameter(const FitSpec& s) { return s.parameters.at(0); }
const FitMaterialTestSpec& first_test(const FitSpec& s) { return s.material_tests.at(0); }

std::vector<FitTable> declare_tables() {
  return {
      {"", false, false, "Beside the tables below, which are the other top-level names."},
      {"case", true, true, "A case file and the tank run fitted to it, one table per run."},
      {"parameter", true, true, "A free parameter of the cases, one table per parameter."},
      {"material_test", true, false,
       "A lab test of the material fitted with the tank runs (docs/calibration.md, \"Material-test data\")."},
      {"solver", false, false, "How the fit is solved; every key has a default."},
      {"adequacy", false, false, "The lack-of-fit verdict (docs/calibration.md, \"Lack of fit\")."},
      {"discrepancy", false, false,
       "A Gaussian process along the pipe added to the model (docs/calibration.md, \"A discrepancy model\")."},
  };
}

// Long by design: the whole schema, one statement per key, reads best as
// one list.
std::vector<FitKey> declare_keys() {
  Builder b;
  {
    FitKey& name = b.add("name", KeyType::String, "", {}, "the fit's name in summaries and reports");
    name.default_text = "the file's name without .toml";
    name.get = [](const FitSpec& s) -> KeyValue { return s.name; };
  }

  b.table = "case";
  b.required("file", KeyType::Path, "", "the case file (relative to the fit file)",
             [](const FitSpec& s) -> KeyValue { return first_case(s).file.string(); });
  b.required("data", KeyType::Path, "", "the tank run (CSV) fitted to the case, relative to the fit file",
             [](const FitSpec& s) -> KeyValue { return first_case(s).data.string(); });
  b.number("weight", "", positive, 1.0, "factor on the run's squared residuals",
           [](const FitSpec& s) -> KeyValue { return first_case(s).weight; });
  {
    FitKey& set = b.add("set", KeyType::String, "", {}, "overrides of the case's keys, as --set: [\"key=value\", ...]");
    set.array = true;
    set.default_text = "[]";
    set.by_hand = true;
  }
  b.boolean("check_metadata", true,
            "compare the run's metadata (rpm, current_speed, length_in_air, name) with the case",
            [](const FitSpec& s) -> KeyValue { return first_case(s).check_metadata; });

  b.table = "parameter";
  {
    FitKey& name =
        b.required("name", KeyType::String, "", "the case key the fit varies, e.g. hydro.fy_scale; each at most once",
                   [](const FitSpec& s) -> KeyValue { return first_parameter(s).name; });
    name.by_hand = true;
    name.allowed_text = "a key marked *fit* in docs/case-keys.md";
  }
  b.required("initial", KeyType::Number, "as name",
             "starting value of the fit (the nominal point of a sensitivity study)",
             [](const FitSpec& s) -> KeyValue { return first_parameter(s).initial; })
      .allowed_text = "[lower, upper]";
  b.required("lower", KeyType::Number, "as name", "lower bound", [](const FitSpec& s) -> KeyValue {
     return first_parameter(s).lower;
   }).allowed_text = "finite; > 0 with transform = `log`";
  b.required("upper", KeyType::Number, "as name", "upper bound", [](const FitSpec& s) -> KeyValue {
     return first_parameter(s).upper;
   }).allowed_text = "> lower";
  b.choice<ParameterScope>("scope", {"shared", "per-case"}, "one value for every case, or one per case",
                           [](const FitSpec& s) { return first_parameter(s).scope; });
  b.choice<ParameterTransform>("transform", {"none", "log"},
                               "the optimizer works in p or in log p (morris and sobol sample log-uniformly)",
                               [](const FitSpec& s) { return first_parameter(s).transform; });
  b.choice<ParameterPrior>(
      "prior", {"uniform", "normal"},
      "prior of `ancfit posterior`: uniform within the bounds, or normal truncated to them (the fit ignores it)",
      [](const FitSpec& s) { return first_parameter(s).prior; });
  b.number("prior_mean", "as name", finite, std::nullopt,
           "mean of the normal prior; required with prior = \"normal\", refused otherwise")
      .default_text = "-";
  b.number("prior_sd", "as name", positive, std::nullopt, "standard deviation of the normal prior (as prior_mean)")
      .default_text = "-";

  b.table = "material_test";
  b.required("data", KeyType::Path, "", "the test's CSV (stretch, nominal_stress, sigma), relative to the fit file",
             [](const FitSpec& s) -> KeyValue { return first_test(s).data.string(); });
  b.number("weight", "", positive, 1.0, "factor on the test's squared residuals",
           [](const FitSpec& s) -> KeyValue { return first_test(s).weight; });
  {
    FitKey& kind = b.choice<HomogeneousTest>("kind", {"uniaxial", "equibiaxial"},
                                             "the test; one that disagrees with the file's `# kind` is an error", {});
    kind.default_value.reset();
    kind.default_text = "the file's, else \"uniaxial\"";
    // "" when not given.
    kind.get = [choices = kind.choices](const FitSpec& s) -> KeyValue {
      const auto& given = first_test(s).kind;
      return given ? choices.at(static_cast<std::size_t>(*given)) : std::string();
    };
  }

  b.table = "solver";
  b.choice<FitBackend>("backend", {"ceres", "nlopt"}, "the optimizer",
                       [](const FitSpec& s) { return s.solver.backend; });
  {
    std::vector<std::string> all = ceres_algorithms();
    all.insert(all.end(), nlopt_algorithms().begin(), nlopt_algorithms().end());
    FitKey& algorithm = b.choice<TrustRegion>(
        "algorithm", std::move(all), "Ceres' trust-region strategy, or the NLopt algorithm as NLopt spells it", {});
    algorithm.by_hand = true;
    algorithm.get = [](const FitSpec& s) -> KeyValue { return algorithm_name(s.solver); };
    algorithm.default_text =
        "\"" + ceres_algorithms().front() + "\" (ceres), \"" + nlopt_algorithms().front() + "\" (nlopt)";
    std::string allowed;
    for (const auto* list : {&ceres_algorithms(), &nlopt_algorithms()}) {
      allowed += allowed.empty() ? "ceres: " : "; nlopt: ";
      for (std::size_t i = 0; i < list->size(); ++i) allowed += (i ? " \\| `" : "`") + (*list)[i] + "`";
    }
    algorithm.allowed_text = allowed;
  }
  {
    std::vector<std::string> local;
    for (const auto& name : nlopt_algorithms())
      if (name.rfind("L", 0) == 0) local.push_back(name);
    FitKey& key = b.add("local_algorithm", KeyType::Choice, "", {}, "the local optimizer of G_MLSL_LDS (nlopt)");
    key.choices = local;
    key.default_value = local.front();
    key.get = [](const FitSpec& s) -> KeyValue { return s.solver.local_algorithm; };
  }
  b.choice<DerivativeMethod>(
      "jacobian", {"exact", "central"},
      "the Jacobian: implicit differentiation of the steady solve, or central differences of whole solves",
      [](const FitSpec& s) { return s.solver.jacobian; });
  // Each start is a whole fit: 10000 are days of the demo's.
  b.integer("multistart", integers(0, 10000), 0, "starts at Sobol' points inside the bounds, after the initial values",
            [](const FitSpec& s) -> KeyValue { return s.solver.multistart; });
  b.integer("seed", at_least(0), 1, "seed of the Sobol' points and of NLopt's stochastic algorithms",
            [](const FitSpec& s) -> KeyValue { return static_cast<int>(s.solver.seed); });
  b.choice<RobustLoss>("loss", {"none", "huber", "cauchy"}, "robust loss on the residuals in units of sigma",
                       [](const FitSpec& s) { return s.solver.loss; });
  b.number("loss_scale", "", non_negative, 0.0,
           "scale of the loss in units of sigma; 0: " + format_number(kHuberDefaultScale) + " (huber), " +
               format_number(kCauchyDefaultScale) + " (cauchy)",
           [](const FitSpec& s) -> KeyValue { return s.solver.loss_scale; });
  b.integer("max_iterations", integers(1, 1000000), 100, "Ceres iterations; NLopt evaluates 10 times as many points",
            [](const FitSpec& s) -> KeyValue { return s.solver.max_iterations; });
  b.integer("threads", integers(1, 1024), 2, "cases solved concurrently",
            [](const FitSpec& s) -> KeyValue { return s.solver.threads; });
  b.choice<MatchBy>("match", {"depth", "arc-length"},
                    "the model is compared with a marker at its measured depth or at its arc length s",
                    [](const FitSpec& s) { return s.solver.match; });

  b.table = "adequacy";
  b.number("level", "", open(0.0, 0.5), 1e-3, "the false alarm rate of the lack-of-fit verdict",
           [](const FitSpec& s) -> KeyValue { return s.adequacy.level; })
      .bound_note = " (the false alarm rate of the verdict)";

  b.table = "discrepancy";
  b.choice<DiscrepancyModel>("model", {"none", "gp"},
                             "no discrepancy, or a Gaussian process; the other keys only with \"gp\"",
                             [](const FitSpec& s) { return s.discrepancy.model; });
  b.choice<DiscrepancyKernel>("kernel", {"matern52", "squared-exponential"}, "the process's correlation along the pipe",
                              [](const FitSpec& s) { return s.discrepancy.kernel; });
  {
    FitKey& amplitude = b.number("amplitude", "", closed(0.0, 1.0), std::nullopt,
                                 "fixed amplitude, a fraction of each coordinate's RMS deflection, <= max_amplitude");
    amplitude.default_text = "estimated";
    amplitude.bound_note = " (a fraction of the RMS deflection)";
  }
  {
    FitKey& length = b.number("length_scale", "m", positive, std::nullopt, "fixed length scale along the pipe");
    length.default_text = "estimated";
    length.bound_note = " (m)";
  }
  {
    FitKey& correlation = b.number("case_correlation", "", closed(0.0, 0.99), kDefaultCaseCorrelation,
                                   "correlation of the discrepancy between cases; \"estimated\": by the likelihood",
                                   [](const FitSpec& s) -> KeyValue { return s.discrepancy.case_correlation; });
    correlation.by_hand = true;
    correlation.allowed_text = "[0, 0.99] or `estimated`";
    correlation.bound_note = " or \"estimated\"";
  }
  b.number("max_amplitude", "", open_closed(0.0, 1.0), 0.25, "upper bound of the estimated amplitude",
           [](const FitSpec& s) -> KeyValue { return s.discrepancy.max_amplitude; })
      .bound_note = " (a discrepancy as large as the profile explains the data without the model)";
  {
    FitKey& lower =
        b.number("length_scale_lower", "m", positive, std::nullopt, "lower bound of the estimated length scale");
    lower.default_text = "twice the median marker spacing";
    lower.bound_note = " (m)";
    FitKey& upper =
        b.number("length_scale_upper", "m", positive, std::nullopt, "upper bound of the estimated length scale");
    upper.default_text = "the span of the markers";
    upper.allowed_text = "> 0, > length_scale_lower";
    upper.bound_note = " (m)";
  }
  return std::move(b.keys);
}

std::string type_name(const FitKey& key) {
  std::string name;
  switch (key.type) {
    case KeyType::Number:
      name = "number";
      break;
    case KeyType::Integer:
      name = "integer";
      break;
    case KeyType::Boolean:
      name = "bool";
      break;
    case KeyType::String:
      name = "string";
      break;
    case KeyType::Choice:
      name = "choice";
      break;
    case KeyType::Path:
      name = "path";
      break;
    case KeyType::NumberPairs:
      name = "[[a, b], ...]";
      break;
    case KeyType::Vector3:
      name = "[x, y, z]";
      break;
  }
  return key.array ? "[" + name + ", ...]" : name;
}

std::string value_text(const KeyValue& value) {
  if (const auto* d = std::get_if<double>(&value)) return format_number(*d);
  if (const auto* i = std::get_if<int>(&value)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  if (const auto* s = std::get_if<std::string>(&value)) return "\"" + *s + "\"";
  throw std::logic_error("fit schema: a default of no fit-file type");
}

std::string default_cell(const FitKey& key) {
  if (key.required) return "required";
  if (!key.default_text.empty()) return key.default_text;
  if (key.default_value) return value_text(*key.default_value);
  return "-";
}

std::string allowed_cell(const FitKey& key) {
  if (!key.allowed_text.empty()) return key.allowed_text;
  if (!key.choices.empty()) {
    std::string text;
    for (std::size_t i = 0; i < key.choices.size(); ++i) text += (i ? " \\| " : "") + ("`" + key.choices[i] + "`");
    return text;
  }
  return key.bound.text();
}

std::string heading(const FitTable& table) {
  if (table.name.empty()) return "top level";
  if (!table.repeatable) return "[" + table.name + "] (optional)";
  return "[[" + table.name + "]] (" + (table.required ? "at least one" : "optional, repeatable") + ")";
}

}  // namespace

std::string FitKey::dotted() const {
  if (table.empty()) return name;
  const FitTable* t = find_fit_table(table);
  return table + (t && t->repeatable ? ".<index>." : ".") + name;
}

const std::vector<FitTable>& fit_tables() {
  static const std::vector<FitTable> tables = declare_tables();
  return tables;
}

const FitTable* find_fit_table(std::string_view name) {
  for (const FitTable& table : fit_tables())
    if (table.name == name) return &table;
  return nullptr;
}

const std::vector<FitKey>& fit_schema() {
  static const std::vector<FitKey> keys = declare_keys();
  return keys;
}

const FitKey* find_fit_key(std::string_view table, std::string_view name) {
  for (const FitKey& key : fit_schema())
    if (key.table == table && key.name == name) return &key;
  return nullptr;
}

const FitKey& fit_key(std::string_view table, std::string_view name) {
  if (const FitKey* key = find_fit_key(table, name)) return *key;
  throw std::logic_error("fit schema: " + std::string(table) + "." + std::string(name) + " is not declared");
}

const std::vector<std::string>& fit_key_names(std::string_view table) {
  static const std::map<std::string, std::vector<std::string>, std::less<>> names = [] {
    std::map<std::string, std::vector<std::string>, std::less<>> n;
    for (const FitKey& key : fit_schema()) n[key.table].push_back(key.name);
    for (const FitTable& t : fit_tables())
      if (!t.name.empty()) n[""].push_back(t.name);
    return n;
  }();
  static const std::vector<std::string> none;
  const auto it = names.find(table);
  return it == names.end() ? none : it->second;
}

const std::vector<std::string>& ceres_algorithms() {
  static const std::vector<std::string> names = {"levenberg-marquardt", "dogleg"};
  return names;
}

const std::vector<std::string>& nlopt_algorithms() {
  static const std::vector<std::string> names = {"LN_BOBYQA",  "LN_SBPLX", "LN_NELDERMEAD", "LN_COBYLA", "GN_DIRECT_L",
                                                 "GN_CRS2_LM", "GN_ISRES", "G_MLSL_LDS",    "LD_LBFGS",  "LD_SLSQP"};
  return names;
}

std::string fit_keys_markdown() {
  std::string text =
      "# Fit-file keys\n\n"
      "Generated from the schema (src/problem/fit_schema.cpp) by `ancfit check --fit-keys`; a\n"
      "test keeps this page equal to it.  A fit file (fits/*.toml, docs/calibration.md) names\n"
      "the cases and tank runs of a calibration, its free parameters and how to solve it;\n"
      "any other key is an error.  Units are SI; paths are relative to the fit file.\n"
      "Default \"-\": the key has no value unless given.\n";
  for (const FitTable& table : fit_tables()) {
    text += "\n## " + heading(table) + "\n\n" + table.doc + "\n\n";
    text += "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
    for (const FitKey& key : fit_schema()) {
      if (key.table != table.name) continue;
      text += "| `" + key.name + "` | " + type_name(key) + " | " + key.unit + " | " + default_cell(key) + " | " +
              allowed_cell(key) + " | " + key.doc + " |\n";
    }
  }
  return text;
}

}  // namespace ancfit
