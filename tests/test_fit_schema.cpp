// The fit-file schema: the key reference docs/fit-keys.md is the schema's,
// every key the shipped fit files give is declared, an undeclared key is
// refused with the closest declared one, and each declared default, choice
// and value is what the reader puts into the FitSpec.
#include <catch2/catch.hpp>
#include <toml++/toml.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/problem/fit_schema.hpp"
#include "ancfit/problem/fit_spec.hpp"
#include "run_ancfit.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using ancfit::FitKey;
using ancfit::FitSpec;
using ancfit::KeyBound;
using ancfit::KeyType;
using ancfit::KeyValue;

namespace {

using ancfit::test::kSource;

std::vector<fs::path> shipped_fit_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(kSource + "/fits"))
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

// A fit file of one case and one parameter, with `extra` lines in each table
// ("" the top level); the optional tables appear when `extra` names them.
std::string fit_text(const std::map<std::string, std::string>& extra) {
  const auto lines = [&](const std::string& table) {
    const auto it = extra.find(table);
    return it == extra.end() ? std::string() : it->second;
  };
  std::string text = lines("");
  text += "[[case]]\nfile = \"" + kSource + "/experiments/osaka/table52_250rpm.toml\"\ndata = \"" + kSource +
          "/experiments/osaka/runs/synthetic_250rpm.csv\"\n" + lines("case");
  text += "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.0\nlower = 0.5\nupper = 3.0\n" + lines("parameter");
  if (extra.count("material_test"))
    text += "[[material_test]]\ndata = \"" + kSource + "/experiments/materials/teflon_uniaxial_synthetic.csv\"\n" +
            lines("material_test");
  for (const char* table : {"solver", "adequacy", "discrepancy"})
    if (extra.count(table)) text += std::string("[") + table + "]\n" + lines(table);
  return text;
}

std::string error_of(const fs::path& file) {
  try {
    ancfit::read_fit_spec(file);
  } catch (const ancfit::InputError& error) {
    return error.what();
  }
  return "no error";
}

std::string toml_text(const KeyValue& value) {
  if (const auto* d = std::get_if<double>(&value)) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", *d);
    std::string t = text;
    return t.find_first_of(".e") == std::string::npos ? t + ".0" : t;
  }
  if (const auto* i = std::get_if<int>(&value)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&value)) return *b ? "true" : "false";
  return "\"" + std::get<std::string>(value) + "\"";
}

// Everything the reader puts into a FitSpec, numbers to the bit.
std::string dump(const FitSpec& s) {
  std::ostringstream out;
  out << std::hexfloat;
  out << "name " << s.name << "\n";
  for (const auto& c : s.cases) {
    out << "case " << c.file << " " << c.data << " " << c.weight << " " << c.check_metadata << " "
        << c.material.has_value();
    for (const auto& o : c.overrides) out << " set " << o;
    out << "\n";
  }
  for (const auto& p : s.parameters)
    out << "parameter " << p.name << " " << p.initial << " " << p.lower << " " << p.upper << " " << int(p.scope) << " "
        << int(p.transform) << " " << int(p.prior) << " " << p.prior_mean << " " << p.prior_sd << "\n";
  for (const auto& m : s.material_tests)
    out << "material_test " << m.data << " " << m.weight << " " << (m.kind ? int(*m.kind) : -1) << "\n";
  const auto& v = s.solver;
  out << "solver " << int(v.backend) << " " << int(v.trust_region) << " " << v.nlopt_algorithm << " "
      << v.local_algorithm << " " << int(v.jacobian) << " " << v.multistart << " " << v.seed << " " << int(v.loss)
      << " " << v.loss_scale << " " << v.max_iterations << " " << v.threads << " " << int(v.match) << " "
      << v.tolerances.function << " " << v.tolerances.gradient << " " << v.tolerances.parameter << " "
      << v.tolerances.xtol_rel << " " << v.tolerances.ftol_rel << " " << v.tolerances.local_xtol_rel << " "
      << v.tolerances.local_ftol_rel << "\n";
  out << "adequacy " << s.adequacy.level << "\n";
  const auto& d = s.discrepancy;
  const auto optional = [&](const std::optional<double>& x) { out << " " << (x ? std::to_string(*x) : "-"); };
  out << "discrepancy " << int(d.model) << " " << int(d.kernel) << " " << d.case_correlation << " "
      << d.estimate_case_correlation << " " << d.max_amplitude;
  for (const auto* x : {&d.amplitude, &d.length_scale, &d.length_scale_lower, &d.length_scale_upper}) optional(*x);
  out << "\n";
  return out.str();
}

}  // namespace

TEST_CASE("docs/fit-keys.md is the fit schema's key reference", "[fit_schema]") {
  std::ifstream in(kSource + "/docs/fit-keys.md");
  REQUIRE(in.is_open());
  std::ostringstream text;
  text << in.rdbuf();
  // On a difference: build/ancfit check --fit-keys > docs/fit-keys.md
  CHECK(text.str() == ancfit::fit_keys_markdown());

  ancfit::test::TempDir dir;
  const ancfit::test::Run run = ancfit::test::run_ancfit(dir, "check --fit-keys");
  CHECK(run.status == 0);
  CHECK(run.out == ancfit::fit_keys_markdown());
}

TEST_CASE("every key of every shipped fit file is declared in the fit schema", "[fit_schema]") {
  const auto files = shipped_fit_files();
  CHECK(files.size() >= 6);
  for (const fs::path& file : files) {
    INFO(file.string());
    const toml::table root = toml::parse_file(file.string());
    for (const auto& [name, node] : root) {
      const std::string key(name.str());
      INFO(key);
      std::vector<const toml::table*> entries;
      if (const auto* t = node.as_table()) entries.push_back(t);
      if (const auto* a = node.as_array())
        for (const auto& item : *a)
          if (const auto* t = item.as_table()) entries.push_back(t);
      if (entries.empty()) {
        CHECK(ancfit::find_fit_key("", key) != nullptr);
        continue;
      }
      const ancfit::FitTable* table = ancfit::find_fit_table(key);
      REQUIRE(table != nullptr);
      CHECK(table->repeatable == node.is_array());
      for (const toml::table* t : entries)
        for (const auto& [inner, value] : *t) {
          INFO(key + "." + std::string(inner.str()));
          CHECK(ancfit::find_fit_key(key, inner.str()) != nullptr);
        }
    }
    CHECK_NOTHROW(ancfit::read_fit_spec(file));
  }
}

TEST_CASE("an undeclared fit-file key in each table is refused with the closest declared one", "[fit_schema]") {
  ancfit::test::TempDir dir;
  int refused = 0;
  for (const ancfit::FitTable& table : ancfit::fit_tables()) {
    const std::string prefix = table.name.empty() ? "" : table.name + (table.repeatable ? ".0." : ".");
    const std::vector<std::string>& names = ancfit::fit_key_names(table.name);
    REQUIRE_FALSE(names.empty());
    // discrepancy keys other than model need model = "gp" to mean anything,
    // but an unknown key is refused first.
    for (const std::string& name : names) {
      const std::string typo = name.substr(0, name.size() - 1);
      INFO(prefix + typo);
      REQUIRE(std::find(names.begin(), names.end(), typo) == names.end());
      const fs::path file = dir.write("typo.toml", fit_text({{table.name, typo + " = 1\n"}}));
      const std::string message = error_of(file);
      CHECK_THAT(message,
                 Catch::StartsWith(file.string() + ":") &&
                     Catch::EndsWith(": " + prefix + typo + ": unknown key (did you mean " + prefix + name + "?)"));
      ++refused;
    }
    // Nothing close: the message lists the table's keys.
    std::string list;
    for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
    const fs::path file = dir.write("colour.toml", fit_text({{table.name, "colour = 1\n"}}));
    CHECK_THAT(error_of(file),
               Catch::StartsWith(file.string() + ":") &&
                   Catch::EndsWith(": " + prefix + "colour: unknown key (expected one of " + list + ")"));
  }
  CHECK(refused == int(ancfit::fit_schema().size()) + int(ancfit::fit_tables().size()) - 1);
}

TEST_CASE("each declared fit-file default is what a file without the key reads", "[fit_schema]") {
  ancfit::test::TempDir dir;
  // Without the optional tables, and with each of them given but empty
  // (discrepancy keys other than model only mean something with "gp").
  const FitSpec bare = ancfit::read_fit_spec(dir.write("bare.toml", fit_text({})));
  const FitSpec tables = ancfit::read_fit_spec(dir.write(
      "tables.toml",
      fit_text({{"material_test", ""}, {"solver", ""}, {"adequacy", ""}, {"discrepancy", "model = \"gp\"\n"}})));
  int checked = 0;
  for (const FitKey& key : ancfit::fit_schema()) {
    if (!key.default_value) continue;
    INFO(key.dotted() << " = " << toml_text(*key.default_value));
    REQUIRE(key.get);
    const bool needs_gp = key.table == "discrepancy" && key.name != "model";
    if (key.table != "material_test" && !needs_gp) CHECK(key.get(bare) == *key.default_value);
    if (key.dotted() != "discrepancy.model") CHECK(key.get(tables) == *key.default_value);
    ++checked;
  }
  CHECK(checked >= 20);
  // And the ones without a value read as nothing.
  CHECK(bare.parameters[0].prior_mean == 0.0);
  CHECK_FALSE(tables.material_tests.at(0).kind);
  CHECK_FALSE(tables.discrepancy.amplitude);
  CHECK_FALSE(tables.discrepancy.length_scale);
  CHECK_FALSE(tables.discrepancy.length_scale_lower);
  CHECK_FALSE(tables.discrepancy.length_scale_upper);
  CHECK(bare.name == "bare");
  CHECK(bare.cases[0].overrides.empty());
}

TEST_CASE("every fit-file choice reads as its enum and every value given arrives", "[fit_schema]") {
  ancfit::test::TempDir dir;
  int checked = 0;
  for (const FitKey& key : ancfit::fit_schema()) {
    if (!key.get || key.required || key.table.empty()) continue;
    INFO(key.dotted());
    std::vector<KeyValue> values;
    if (key.type == KeyType::Choice) {
      for (const auto& choice : key.choices) values.emplace_back(choice);
    } else if (key.default_value) {
      const KeyBound& b = key.bound;
      switch (key.type) {
        case KeyType::Number: {
          const double d = std::get<double>(*key.default_value);
          values.emplace_back(b.kind == KeyBound::Kind::Closed || b.kind == KeyBound::Kind::Open ||
                                      b.kind == KeyBound::Kind::OpenClosed
                                  ? 0.5 * (b.lo + b.hi)
                                  : 2.0 * d + 0.5);
          break;
        }
        case KeyType::Integer:
          values.emplace_back(b.kind == KeyBound::Kind::IntegerRange ? int(0.5 * (b.lo + b.hi))
                                                                     : std::get<int>(*key.default_value) + 1);
          break;
        case KeyType::Boolean:
          values.emplace_back(!std::get<bool>(*key.default_value));
          break;
        default:
          break;
      }
    }
    REQUIRE_FALSE(values.empty());
    for (const KeyValue& value : values) {
      if (key.default_value && key.type != KeyType::Choice) CHECK(value != *key.default_value);
      std::map<std::string, std::string> extra = {{key.table, key.name + " = " + toml_text(value) + "\n"}};
      if (key.dotted() == "parameter.<index>.prior" && std::get<std::string>(value) == "normal")
        extra[key.table] += "prior_mean = 1.5\nprior_sd = 0.25\n";
      if (key.table == "discrepancy" && key.name != "model") extra[key.table] += "model = \"gp\"\n";
      if (key.dotted() == "solver.algorithm") {
        const auto& nlopt = ancfit::nlopt_algorithms();
        if (std::find(nlopt.begin(), nlopt.end(), std::get<std::string>(value)) != nlopt.end())
          extra[key.table] += "backend = \"nlopt\"\n";
      }
      INFO(fit_text(extra));
      const FitSpec spec = ancfit::read_fit_spec(dir.write("value.toml", fit_text(extra)));
      CHECK(key.get(spec) == value);
      ++checked;
    }
  }
  CHECK(checked >= 40);
}

TEST_CASE("the shipped fit files read the same with every fit-schema default written out", "[fit_schema]") {
  ancfit::test::TempDir dir;
  for (const fs::path& file : shipped_fit_files()) {
    INFO(file.string());
    const FitSpec spec = ancfit::read_fit_spec(file);
    toml::table root = toml::parse_file(file.string());
    const bool gp = spec.discrepancy.model == ancfit::DiscrepancyModel::GaussianProcess;
    const bool nlopt = spec.solver.backend == ancfit::FitBackend::Nlopt;
    const auto fill = [&](toml::table& t, const std::string& table) {
      for (const FitKey& key : ancfit::fit_schema()) {
        if (key.table != table || !key.default_value || t.contains(key.name)) continue;
        if (table == "discrepancy" && key.name != "model" && !gp) continue;
        if (key.dotted() == "solver.algorithm" && nlopt) continue;
        const KeyValue& v = *key.default_value;
        if (const auto* d = std::get_if<double>(&v)) t.insert(key.name, *d);
        if (const auto* i = std::get_if<int>(&v)) t.insert(key.name, int64_t(*i));
        if (const auto* b = std::get_if<bool>(&v)) t.insert(key.name, *b);
        if (const auto* s = std::get_if<std::string>(&v)) t.insert(key.name, *s);
      }
    };
    fill(root, "");
    for (const ancfit::FitTable& table : ancfit::fit_tables()) {
      if (table.name.empty()) continue;
      if (table.repeatable) {
        if (auto* array = root[table.name].as_array())
          for (std::size_t i = 0; i < array->size(); ++i) {
            toml::table& t = *array->get(i)->as_table();
            fill(t, table.name);
            // Paths relative to the original file.
            for (const char* path : {"file", "data"})
              if (const auto* p = t[path].as_string()) {
                const std::string absolute = (file.parent_path() / p->get()).lexically_normal().string();
                t.insert_or_assign(path, absolute);
              }
          }
      } else {
        if (!root.contains(table.name)) root.insert(table.name, toml::table{});
        fill(*root[table.name].as_table(), table.name);
      }
    }
    std::ostringstream text;
    text << root << "\n";
    const fs::path copy = dir.write(file.filename().string(), text.str());
    INFO(text.str());
    CHECK(dump(ancfit::read_fit_spec(copy)) == dump(spec));
  }
}
