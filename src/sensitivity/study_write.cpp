// The files of a study: sensitivity.json, the CSV tables, report.md and the plots.
#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/plot.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "sensitivity/study_csv.hpp"

namespace ancfit {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

void prepare_directory(const fs::path& directory, bool force) {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  if (!force && fs::exists(directory / "sensitivity.json"))
    throw InputError((directory / "sensitivity.json").string() +
                     ": exists; use --force to overwrite an earlier result");
}

}  // namespace

template <typename Result>
json write_study_outputs(const fs::path& directory, const SensitivityStudy& study, const Result& r,
                         const StudyWriteOptions& options) {
  prepare_directory(directory, options.force);
  json j = study_json(study, r);
  if (!options.source.empty()) j["source"] = options.source;
  for (const auto& [name, text] : study_tables(study, r)) write_file_atomically(directory / name, text);
  write_file_atomically(directory / "report.md", study_report(study, r, options.source));
  write_file_atomically(directory / "sensitivity.json", j.dump(2) + "\n");
  if (options.plots) draw_plots("plot_sensitivity.py", directory);
  return j;
}

template json write_study_outputs(const fs::path&, const SensitivityStudy&, const LocalResult&,
                                  const StudyWriteOptions&);
template json write_study_outputs(const fs::path&, const SensitivityStudy&, const OatResult&, const StudyWriteOptions&);
template json write_study_outputs(const fs::path&, const SensitivityStudy&, const MorrisStudy&,
                                  const StudyWriteOptions&);
template json write_study_outputs(const fs::path&, const SensitivityStudy&, const SobolStudy&,
                                  const StudyWriteOptions&);

}  // namespace ancfit
