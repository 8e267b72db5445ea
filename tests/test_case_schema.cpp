// The case schema: every key round-trips read -> write -> read with a value
// that is not its default, every key the reader accepts is declared, and the
// key reference docs/case-keys.md is the schema's.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ancfit/case/case_io.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/case/schema.hpp"
#include "ancfit/general/errors.hpp"
#include "temp_dir.hpp"

using ancfit::Case;
using ancfit::CaseKey;
using ancfit::KeyType;
using ancfit::KeyValue;

namespace {

std::string number_text(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// Values of the key's type other than `current`, as --set text.
std::vector<std::string> other_values(const CaseKey& key, const KeyValue& current) {
  switch (key.type) {
    case KeyType::Number: {
      const double d = std::get<double>(current);
      return d == 0.0 ? std::vector<std::string>{"0.5", "1.5", "-0.5"}
                      : std::vector<std::string>{number_text(d * 1.25), number_text(d * 0.75)};
    }
    case KeyType::Integer: {
      const int d = std::get<int>(current);
      return {std::to_string(d + 1), std::to_string(d - 1)};
    }
    case KeyType::Boolean:
      return {std::get<bool>(current) ? "false" : "true"};
    case KeyType::String:
      return {"\"renamed\""};
    case KeyType::Choice: {
      std::vector<std::string> values;
      for (const auto& choice : key.choices)
        if (choice != std::get<std::string>(current)) values.push_back("\"" + choice + "\"");
      return values;
    }
    case KeyType::NumberPairs:
      return {"[[0.0, 0.5], [5.0, 0.75]]"};
    default:
      return {};
  }
}

// Bases on which each key means something: a Hookean law given explicitly
// (so that the law can be switched), and a Mooney-Rivlin one.
const std::vector<std::string> kBases = {
    "[material]\nmodel = \"hookean\"\nyoungs_modulus = 6.4e8\npoisson_ratio = 0.46\n",
    "[material]\nmodel = \"mooney-rivlin\"\nc10 = 4.4e7\nc01 = 1.0e7\nbulk_modulus = 1.6e9\n"};

}  // namespace

TEST_CASE("every plain schema key round-trips read then write then read with a value not its default",
          "[case_schema]") {
  ancfit::test::TempDir dir;
  int keys_tested = 0;
  for (const CaseKey& key : ancfit::case_schema()) {
    if (key.handling == ancfit::KeyHandling::ByHand || !key.written) continue;
    INFO(key.dotted());
    bool round_tripped = false;
    for (const auto& base : kBases) {
      const Case base_case = ancfit::parse_case(base, dir.path() / "base.toml");
      if (!key.applies_to(base_case)) continue;
      for (const auto& value : other_values(key, key.get(base_case))) {
        Case changed;
        try {
          changed = ancfit::parse_case(base, dir.path() / "set.toml", {key.dotted() + "=" + value});
        } catch (const ancfit::InputError&) {
          continue;  // e.g. a choice that needs more keys; another value will do
        }
        REQUIRE(key.get(changed) != key.get(base_case));
        const std::string text = ancfit::case_to_toml(changed);
        const Case copy = ancfit::parse_case(text, dir.path() / "copy.toml");
        CHECK(key.get(copy) == key.get(changed));
        CHECK(ancfit::case_to_toml(copy) == text);
        round_tripped = true;
      }
      if (round_tripped) break;
    }
    CHECK(round_tripped);
    ++keys_tested;
  }
  CHECK(keys_tested > 50);
}

TEST_CASE("every key read by hand round-trips through its own snippet", "[case_schema]") {
  ancfit::test::TempDir dir;
  dir.write("forces.csv", "depth,rpm,fx,fy\n0,0,0,0\n");
  // One case text per key the reader handles itself; the test fails when a
  // key is added to the schema without one.
  const std::map<std::string, std::string> snippets = {
      {"material.shear_modulus", "[material]\nmodel = \"neo-hookean\"\nshear_modulus = 3e7\nbulk_modulus = 1e9\n"},
      {"material.c01_fraction",
       "[material]\nmodel = \"mooney-rivlin\"\nshear_modulus = 3e7\nbulk_modulus = 1e9\nc01_fraction = 0.25\n"},
      {"damping.reference_frequency", "[damping]\nratio = 0.02\nreference_frequency = 12.5\n"},
      {"hydro.table", "[hydro]\nmodel = \"table\"\ntable = \"forces.csv\"\n"},
      {"load.<index>.kind", "[[load]]\nkind = \"point\"\ns = 1.0\n"},
      {"load.<index>.force", "[[load]]\nkind = \"distributed\"\nforce = [1.0, 2.0, 3.0]\ns_to = 2.0\n"},
      {"load.<index>.moment", "[[load]]\nkind = \"point\"\ns = 1.0\nmoment = [0.5, 0.0, 0.0]\n"},
      {"load.<index>.s_from", "[[load]]\nkind = \"distributed\"\ns_from = 0.5\ns_to = 2.0\n"},
      {"load.<index>.s_to", "[[load]]\nkind = \"distributed\"\ns_to = 2.5\n"},
      {"load.<index>.s", "[[load]]\nkind = \"point\"\ns = 2.5\n"},
      {"mesh.elements", "[mesh]\nelements = \"auto\"\n"},
  };
  const std::string defaults = ancfit::case_to_toml(Case{});
  using Check = std::function<bool(const Case&)>;
  const std::map<std::string, Check> read_as_given = {
      {"material.shear_modulus", [](const Case& c) { return 2.0 * (c.material.c10 + c.material.c01) == 3e7; }},
      {"material.c01_fraction", [](const Case& c) { return std::abs(c.material.c01 - 0.25 * 3e7 / 2.0) < 1e-9 * 3e7; }},
      {"damping.reference_frequency", [](const Case& c) { return c.damping.reference_frequency == 12.5; }},
      {"hydro.table", [](const Case& c) { return c.hydro.table.filename() == "forces.csv"; }},
      {"load.<index>.kind", [](const Case& c) { return c.loads.at(0).kind == ancfit::LoadKind::Point; }},
      {"load.<index>.force",
       [](const Case& c) {
         return c.loads.at(0).force == ancfit::Vec3{1.0, 2.0, 3.0};
       }},
      {"load.<index>.moment", [](const Case& c) { return c.loads.at(0).moment[0] == 0.5; }},
      {"load.<index>.s_from", [](const Case& c) { return c.loads.at(0).s_from == 0.5; }},
      {"load.<index>.s_to", [](const Case& c) { return c.loads.at(0).s_to == 2.5; }},
      {"load.<index>.s", [](const Case& c) { return c.loads.at(0).s == 2.5; }},
      {"mesh.elements", [](const Case& c) { return c.mesh.auto_elements; }},
  };
  for (const CaseKey& key : ancfit::case_schema()) {
    if (key.handling != ancfit::KeyHandling::ByHand) continue;
    INFO(key.dotted());
    const auto snippet = snippets.find(key.dotted());
    REQUIRE(snippet != snippets.end());
    const Case read = ancfit::parse_case(snippet->second, dir.path() / "hand.toml");
    const std::string text = ancfit::case_to_toml(read);
    CHECK(text != defaults);
    // The key's own value arrived (not only the snippet's other lines).
    REQUIRE(read_as_given.count(key.dotted()));
    CHECK(read_as_given.at(key.dotted())(read));
    const Case copy = ancfit::parse_case(text, dir.path() / "copy.toml");
    CHECK(ancfit::case_to_toml(copy) == text);
  }
}

TEST_CASE("every schema key is accepted by --set and every parameter is settable", "[case_schema]") {
  for (const CaseKey& key : ancfit::case_schema()) {
    INFO(key.dotted());
    // A known key fails (if at all) on its value, never as unknown.
    try {
      ancfit::parse_case("", "k.toml", {(key.table == "load" ? "load.0." + key.name : key.dotted()) + "=0"});
    } catch (const ancfit::InputError& error) {
      CHECK(std::string(error.what()).find("unknown key") == std::string::npos);
    }
    if (key.parameter) CHECK(ancfit::is_parameter(key.dotted()));
  }
  // And nothing else is a parameter.
  for (const auto& path : ancfit::parameter_paths()) {
    INFO(path);
    const auto dot = path.find('.');
    const CaseKey* key = ancfit::find_case_key(path.substr(0, dot), path.substr(dot + 1));
    REQUIRE(key != nullptr);
    CHECK(key->parameter);
  }
}

TEST_CASE("docs/case-keys.md is the schema's key reference", "[case_schema]") {
  std::ifstream in(std::string(ANCFIT_SOURCE_DIR) + "/docs/case-keys.md");
  REQUIRE(in.is_open());
  std::ostringstream text;
  text << in.rdbuf();
  // On a difference: build/ancfit check --keys > docs/case-keys.md
  CHECK(text.str() == ancfit::case_keys_markdown());
}

TEST_CASE("the element's law names are the schema's spelling of material.model", "[case_schema]") {
  // fem/ names its laws without the schema (it sits below case/); a law
  // renamed in one place and not the other would name it wrongly in errors.
  for (ancfit::MaterialModel model :
       {ancfit::MaterialModel::Hookean, ancfit::MaterialModel::NeoHookean, ancfit::MaterialModel::MooneyRivlin})
    CHECK(std::string(ancfit::law_name(model)) == ancfit::to_string(model));
}
