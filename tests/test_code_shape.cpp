// The shape of the code the README promises: no function of src/ longer
// than about 80 lines (90 here) without a reason written above it, a
// comment line "Long by design: ..." in the block just above the signature.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr int kLongFunctionLines = 90;

struct Definition {
  int first_line, last_line;  // of the body: the line with its "{" and with its "}"
  bool reason;                // "Long by design:" in the comment block above
  bool type;                  // a class, struct or enum: its functions are inside
};

// Top-level brace blocks of a source, namespaces not counted: functions,
// classes and initializers (strings, characters and // comments skipped).
std::vector<Definition> definitions(const std::vector<std::string>& lines) {
  std::vector<Definition> out;
  int depth = 0, start = -1;
  const std::regex namespace_open("^\\s*(namespace\\b[^{]*|extern \"C\"\\s*)\\{");
  const std::regex namespace_close("^\\}\\s*//\\s*namespace");
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    const std::string& line = lines[i];
    if (std::regex_search(line, namespace_open) || std::regex_search(line, namespace_close)) continue;
    bool in_string = false, in_char = false;
    for (std::size_t c = 0; c < line.size(); ++c) {
      const char ch = line[c];
      if (in_string || in_char) {
        if (ch == '\\')
          ++c;
        else if ((in_string && ch == '"') || (in_char && ch == '\''))
          in_string = in_char = false;
        continue;
      }
      if (ch == '/' && c + 1 < line.size() && line[c + 1] == '/') break;
      if (ch == '"')
        in_string = true;
      else if (ch == '\'')
        in_char = true;
      else if (ch == '{' && depth++ == 0)
        start = i;
      else if (ch == '}' && --depth == 0 && start >= 0) {
        // The comment block above the signature: back over the signature's
        // lines to the first blank, comment or end of a statement.
        int j = start;
        while (j > 0 && !lines[j - 1].empty() && lines[j - 1].find("//") != 0 && lines[j - 1].back() != ';' &&
               lines[j - 1].back() != '}')
          --j;
        bool reason = false;
        for (int k = j - 1; k >= 0 && lines[k].find("//") == 0; --k)
          reason = reason || lines[k].find("Long by design:") != std::string::npos;
        const bool type = std::regex_search(lines[j], std::regex("^(template <[^>]*> )?(class|struct|enum)\\b"));
        out.push_back({start, i, reason, type});
        start = -1;
      }
    }
  }
  return out;
}

std::vector<std::string> read_lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace

TEST_CASE("no function of src/ over about 80 lines without a reason written above it", "[shape]") {
  std::string listing;
  int functions = 0, long_ones = 0;
  for (const auto& entry : fs::recursive_directory_iterator(fs::path(ANCFIT_SOURCE_DIR) / "src")) {
    if (entry.path().extension() != ".cpp") continue;
    const std::vector<std::string> lines = read_lines(entry.path());
    for (const Definition& d : definitions(lines)) {
      ++functions;
      const int length = d.last_line - d.first_line + 1;
      if (d.type || length <= kLongFunctionLines) continue;
      ++long_ones;
      if (!d.reason)
        listing += "\n  " + fs::relative(entry.path(), ANCFIT_SOURCE_DIR).string() + ":" +
                   std::to_string(d.first_line + 1) + ": " + std::to_string(length) + " lines";
    }
  }
  CHECK(functions > 500);
  CHECK(long_ones > 0);  // the scan sees the long ones that have their reason
  INFO("functions over " << kLongFunctionLines << " lines with no \"Long by design:\" above:" << listing);
  CHECK(listing.empty());
}

TEST_CASE("the function scan measures bodies and finds the reason above the signature", "[shape]") {
  const std::vector<std::string> lines = {
      "namespace ancfit {",            // 0: not a body
      "// Long by design: a reason.",  // 1
      "int f(int a,",                  // 2
      "      int b) {",                // 3: body opens
      "  const char* s = \"}{\";",     // 4: braces in a string
      "  if (a) { return '}'; }",      // 5
      "  return b;  // }",             // 6: brace in a comment
      "}",                             // 7: body closes
      "",                              // 8
      "int g() {",                     // 9
      "  return 0;",                   // 10
      "}",                             // 11
      "class Reader {",                // 12: a type, not a function
      " public:",                      // 13
      "  int h() { return 1; }",       // 14
      "};",                            // 15
      "}  // namespace ancfit",        // 16
  };
  const std::vector<Definition> d = definitions(lines);
  REQUIRE(d.size() == 3);
  CHECK(d[0].first_line == 3);
  CHECK(d[0].last_line == 7);
  CHECK(d[0].reason);
  CHECK(d[1].first_line == 9);
  CHECK(d[1].last_line == 11);
  CHECK_FALSE(d[1].reason);
  CHECK_FALSE(d[1].type);
  CHECK(d[2].type);
  CHECK(d[2].first_line == 12);
}
