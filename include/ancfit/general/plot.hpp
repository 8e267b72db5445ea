// Drawing the plots of a result directory with the project's Python scripts.
#pragma once

#include <filesystem>
#include <string>

namespace ancfit {

// Runs `python3 tools/<script> DIRECTORY`, its output going to
// DIRECTORY/plots.log.  The results are written before the plots are drawn,
// so a failure (no Python, no matplotlib) is a warning on stderr, not an error.
// After a failure the plots (.png, .svg) in DIRECTORY/plots that were there
// before and were not rewritten (an earlier run's, under --force or
// --resume) are removed, so that no plot shows other results than the
// files beside it; the warning says how many.
void draw_plots(const std::string& script, const std::filesystem::path& directory);

}  // namespace ancfit
