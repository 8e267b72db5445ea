#include "ancfit/general/plot.hpp"

#include <cstdio>
#include <cstdlib>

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
  if (std::system(command.c_str()) != 0)
    std::fprintf(stderr, "ancfit: warning: plotting failed (see %s); the results are written\n",
                 (directory / "plots.log").string().c_str());
}

}  // namespace ancfit
