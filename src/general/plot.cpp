#include "ancfit/general/plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#ifndef ANCFIT_TOOLS_DIR
#define ANCFIT_TOOLS_DIR "tools"
#endif

namespace ancfit {

namespace fs = std::filesystem;

void draw_plots(const std::string& script, const fs::path& directory) {
  const fs::path path = fs::path(ANCFIT_TOOLS_DIR) / script;
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string command = python + " '" + path.string() + "' '" + directory.string() + "' > '" +
                              (directory / "plots.log").string() + "' 2>&1";
  // The plots there now (an earlier run's), with their times: after a
  // failure those the script did not rewrite are removed.
  std::vector<std::pair<fs::path, fs::file_time_type>> earlier;
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory / "plots", error)) {
    std::error_code ignored;
    const std::string extension = entry.path().extension().string();
    if (entry.is_regular_file(ignored) && (extension == ".png" || extension == ".svg"))
      earlier.emplace_back(entry.path(), entry.last_write_time(ignored));
  }
  if (std::system(command.c_str()) == 0) return;
  int removed = 0;
  for (const auto& [plot, time] : earlier) {
    std::error_code ignored;
    if (fs::last_write_time(plot, ignored) == time && fs::remove(plot, ignored)) ++removed;
  }
  std::fprintf(stderr, "ancfit: warning: plotting failed (see %s); the results are written%s\n",
               (directory / "plots.log").string().c_str(),
               removed ? ("; " + std::to_string(removed) + " plots of an earlier run removed from " +
                          (directory / "plots").string())
                             .c_str()
                       : "");
}

}  // namespace ancfit
