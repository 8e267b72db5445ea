// The layer order of the README ("Where things are", the line "Layer
// order: `...`") is the include graph of src/ and include/ancfit/: every
// `#include "ancfit/<layer>/..."` and every private header ("<layer>/x.hpp",
// beside its sources in src/<layer>/) names the layer itself or one below
// it, and no public header includes a private one.  Kept true the way
// docs/case-keys.md is: a new include that goes up or sideways fails here.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "temp_dir.hpp"

namespace fs = std::filesystem;
using ancfit::test::read_text;

namespace {

// "general < fem < ... < sensitivity, fit < cli": the rank of each layer;
// layers of one rank (separated by commas) may not include each other.
std::map<std::string, int> parse_layer_order(const std::string& order) {
  std::map<std::string, int> rank;
  std::stringstream levels(order);
  std::string level;
  int r = 0;
  while (std::getline(levels, level, '<')) {
    std::stringstream names(level);
    std::string name;
    while (std::getline(names, name, ',')) {
      const auto first = name.find_first_not_of(' '), last = name.find_last_not_of(' ');
      if (first != std::string::npos) rank[name.substr(first, last - first + 1)] = r;
    }
    ++r;
  }
  return rank;
}

struct IncludeEdge {
  std::string file, included, from_layer, to_layer;
  bool is_private;  // "<layer>/x.hpp" (src/<layer>/), not "ancfit/<layer>/x.hpp"
};

// The edges the order does not allow: up, sideways, or a private header
// from a public one.
std::vector<std::string> violations(const std::map<std::string, int>& rank, const std::vector<IncludeEdge>& edges) {
  std::vector<std::string> out;
  for (const IncludeEdge& e : edges) {
    const bool from_public_header = e.file.rfind("include/", 0) == 0;
    const bool downward = e.to_layer == e.from_layer || rank.at(e.to_layer) < rank.at(e.from_layer);
    // A private header keeps its parser's or its helpers' types out of the
    // installed API: sources below it may use it, public headers never.
    const bool allowed = downward && !(e.is_private && from_public_header);
    if (!allowed) out.push_back(e.file + ": " + e.included + " (" + e.from_layer + " -> " + e.to_layer + ")");
  }
  return out;
}

std::string layer_order_line() {
  const std::string readme = read_text(fs::path(ANCFIT_SOURCE_DIR) / "README.md");
  std::smatch match;
  REQUIRE(std::regex_search(readme, match, std::regex("Layer order: `([^`]+)`")));
  return match[1];
}

}  // namespace

TEST_CASE("the include graph of src/ and include/ follows the README's layer order", "[layers]") {
  const std::map<std::string, int> rank = parse_layer_order(layer_order_line());
  REQUIRE(rank.size() >= 9);
  const fs::path root(ANCFIT_SOURCE_DIR);
  // Every layer folder is in the order, and every layer of the order exists.
  for (const fs::path top : {root / "src", root / "include" / "ancfit"})
    for (const auto& entry : fs::directory_iterator(top))
      if (entry.is_directory()) {
        INFO(entry.path().string());
        CHECK(rank.count(entry.path().filename().string()) == 1);
      }
  for (const auto& [layer, r] : rank) {
    INFO(layer);
    CHECK(fs::is_directory(root / "src" / layer));
  }

  const std::regex include_line("#include \"(ancfit/)?([a-z_]+)/[^\"]+\"");
  std::vector<IncludeEdge> edges;
  int files = 0;
  for (const fs::path top : {root / "src", root / "include" / "ancfit"})
    for (const auto& entry : fs::recursive_directory_iterator(top)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
      const std::string file = fs::relative(entry.path(), root).string();
      const std::string from = fs::relative(entry.path(), top).begin()->string();
      ++files;
      std::istringstream lines(read_text(entry.path()));
      for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (!std::regex_search(line, m, include_line) || m.position(0) != 0) continue;
        const std::string to = m[2];
        if (rank.count(to) == 0) continue;  // "ancfit/version.hpp", <system/...> spelled with quotes
        edges.push_back({file, m[0], from, to, !m[1].matched});
      }
    }
  CHECK(files > 150);
  CHECK(edges.size() > 300);
  const std::vector<std::string> bad = violations(rank, edges);
  std::string listing;
  for (const std::string& b : bad) listing += "\n  " + b;
  INFO("includes against the layer order:" << listing);
  CHECK(bad.empty());
}

TEST_CASE("the layer check catches an include that goes up, sideways or into a private header", "[layers]") {
  // The order as the README has it, and edges that must each be refused.
  const std::map<std::string, int> rank = parse_layer_order(layer_order_line());
  CHECK(rank.at("general") < rank.at("fem"));
  CHECK(rank.at("sensitivity") == rank.at("fit"));
  const std::vector<IncludeEdge> bad = {
      {"include/ancfit/fem/material.hpp", "#include \"ancfit/case/case.hpp\"", "fem", "case", false},
      {"src/fit/posterior.cpp", "#include \"ancfit/sensitivity/x.hpp\"", "fit", "sensitivity", false},
      {"src/fit/posterior.cpp", "#include \"sensitivity/progress_line.hpp\"", "fit", "sensitivity", true},
      {"include/ancfit/fit/a.hpp", "#include \"fit/private.hpp\"", "fit", "fit", true},
  };
  CHECK(violations(rank, bad).size() == bad.size());
  const std::vector<IncludeEdge> good = {
      {"src/case/case.cpp", "#include \"ancfit/fem/material.hpp\"", "case", "fem", false},
      {"src/fit/posterior.cpp", "#include \"fit/private.hpp\"", "fit", "fit", true},
      {"src/data/tank_data.cpp", "#include \"general/csv_reader.hpp\"", "data", "general", true},
  };
  CHECK(violations(rank, good).empty());
}

TEST_CASE("the README's layer table names every public header of its layer", "[layers]") {
  const std::string readme = read_text(fs::path(ANCFIT_SOURCE_DIR) / "README.md");
  const fs::path include = fs::path(ANCFIT_SOURCE_DIR) / "include" / "ancfit";
  int headers = 0;
  for (const auto& folder : fs::directory_iterator(include)) {
    if (!folder.is_directory()) continue;
    const std::string layer = folder.path().filename().string();
    // The table's row of the layer: from "| `<layer>/`" to the end of the line.
    const auto row_start = readme.find("| `" + layer + "/`");
    INFO(layer);
    REQUIRE(row_start != std::string::npos);
    const std::string row = readme.substr(row_start, readme.find('\n', row_start) - row_start);
    for (const auto& header : fs::directory_iterator(folder.path())) {
      if (header.path().extension() != ".hpp") continue;
      ++headers;
      INFO(header.path().filename().string());
      CHECK(row.find("`" + header.path().filename().string() + "`") != std::string::npos);
    }
  }
  CHECK(headers > 60);
}
