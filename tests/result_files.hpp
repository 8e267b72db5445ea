// The files a command leaves in its result directory, compared as the
// README means "bitwise" for a resumed or repeated run: every file to the
// byte, less the wall times (and the dates of calibrated/*.toml), the
// journal's lines in any order (under mpirun rank 0 records the starts as
// they arrive).  The hidden temporaries of write_file_atomically
// (".NAME.XXXXXXXX.tmp") are listed apart: only a kill inside a write
// could leave one.
#pragma once

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "temp_dir.hpp"

namespace ancfit::test {

struct ResultFiles {
  std::map<std::string, std::string> files;  // name under the directory -> content, normalized
  std::vector<std::string> temporaries;      // names of write_file_atomically's temporaries
};

inline bool is_atomic_temporary(const std::filesystem::path& file) {
  const std::string name = file.filename().string();
  return name.size() > 5 && name[0] == '.' && name.substr(name.size() - 4) == ".tmp";
}

// `text` without the lines that contain any of `masks`.
inline std::string without_lines_holding(const std::string& text, const std::vector<std::string>& masks) {
  std::string out;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    end = end == std::string::npos ? text.size() : end + 1;
    const std::string line = text.substr(begin, end - begin);
    if (std::none_of(masks.begin(), masks.end(), [&](const std::string& m) { return line.find(m) != line.npos; }))
      out += line;
    begin = end;
  }
  return out;
}

// Every "wall_time_s" and "resumed_iterations" (how long it took, how much
// a resume found done) taken out, at any depth.
inline void erase_timings(nlohmann::json& j) {
  if (j.is_object()) {
    j.erase("wall_time_s");
    j.erase("resumed_iterations");
  }
  if (j.is_structured())
    for (auto& item : j) erase_timings(item);
}

// One file's content as compared: see the top of the file.  The report
// lines masked are those that carry the wall time (fit_report.cpp,
// posterior_report.cpp, study_report.cpp, design_report.cpp).
inline std::string comparable_content(const std::string& name, const std::string& text) {
  const std::filesystem::path path(name);
  if (path.filename() == "journal.jsonl") {
    std::vector<std::string> lines;
    for (std::size_t begin = 0, end; (end = text.find('\n', begin)) != std::string::npos; begin = end + 1)
      lines.push_back(text.substr(begin, end - begin));
    std::sort(lines.begin(), lines.end());
    std::string out;
    for (const std::string& line : lines) out += line + "\n";
    return out;  // a torn last line (no newline) is not a record: left out
  }
  if (path.extension() == ".json") {
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) return "not JSON: " + text;
    erase_timings(j);
    return j.dump(1);
  }
  if (path.extension() == ".md")
    return without_lines_holding(text, {"rejected forward solves", "_ancfit ", " model runs, ", " s with the fit."});
  if (path.extension() == ".toml") return without_lines_holding(text, {"# Calibrated by ancfit"});
  return text;
}

inline ResultFiles result_files(const std::filesystem::path& root) {
  ResultFiles r;
  if (!std::filesystem::exists(root)) return r;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = std::filesystem::relative(entry.path(), root).string();
    if (is_atomic_temporary(entry.path()))
      r.temporaries.push_back(name);
    else
      r.files[name] = comparable_content(name, read_text(entry.path()));
  }
  return r;
}

// The names of `a` and `b` whose contents differ or that only one holds.
inline std::vector<std::string> differing_files(const std::map<std::string, std::string>& a,
                                                const std::map<std::string, std::string>& b) {
  std::vector<std::string> names;
  for (const auto& [name, content] : a)
    if (!b.count(name) || b.at(name) != content) names.push_back(name);
  for (const auto& [name, content] : b)
    if (!a.count(name)) names.push_back(name);
  return names;
}

}  // namespace ancfit::test
