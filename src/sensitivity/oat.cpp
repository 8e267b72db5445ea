// One-at-a-time sweeps: profile families, the other parameters at the base values.
#include <algorithm>
#include <stdexcept>

#include "ancfit/general/errors.hpp"
#include "ancfit/sensitivity/sensitivity_study.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
using namespace study_detail;

OatResult run_oat(const SensitivityStudy& study, const std::vector<Sweep>& sweeps, const StudyRunOptions& options,
                  double ds) {
  const auto start = Clock::now();
  if (sweeps.empty()) throw InputError("oat: nothing to sweep (give --sweep NAME=LO:HI:STEP)");
  if (!(ds > 0.0)) throw InputError("oat: --ds must be > 0");
  const auto names = study.parameter_names();
  const std::vector<double> base = study.base_values();
  const int k = static_cast<int>(names.size());
  // Rows: every value of every sweep, in order.
  std::vector<std::pair<int, int>> row_of;  // (sweep, value index)
  for (std::size_t s = 0; s < sweeps.size(); ++s) {
    if (std::find(names.begin(), names.end(), sweeps[s].parameter) == names.end())
      throw std::invalid_argument("run_oat: '" + sweeps[s].parameter + "' is not a parameter of the study");
    if (sweeps[s].values.empty()) throw InputError("oat: sweep of '" + sweeps[s].parameter + "' has no values");
    for (std::size_t v = 0; v < sweeps[s].values.size(); ++v)
      row_of.emplace_back(static_cast<int>(s), static_cast<int>(v));
  }
  Eigen::MatrixXd design(static_cast<Eigen::Index>(row_of.size()), k);
  for (std::size_t r = 0; r < row_of.size(); ++r) {
    const Sweep& sweep = sweeps[static_cast<std::size_t>(row_of[r].first)];
    const auto column = std::find(names.begin(), names.end(), sweep.parameter) - names.begin();
    for (int i = 0; i < k; ++i) design(static_cast<Eigen::Index>(r), i) = base[static_cast<std::size_t>(i)];
    design(static_cast<Eigen::Index>(r), column) = sweep.values[static_cast<std::size_t>(row_of[r].second)];
  }
  // The outputs, then the profile (s, x, y, z blocks) of each run, in one vector.
  const std::size_t n_out = study.output_names().size();
  const ModelFunction f = [&study, ds](const std::vector<double>& values) {
    SimulationResult r;
    std::vector<double> y = study.outputs(values, &r);
    const Profile p = result_profile(r, ds);
    for (const auto* column : {&p.s, &p.x, &p.y, &p.z}) y.insert(y.end(), column->begin(), column->end());
    return y;
  };
  SampleRunOptions run;
  run.threads = options.threads;
  run.progress = options.progress;
  run.finished = options.finished;
  run.on_run = options.on_run;
  OatResult out;
  out.ds = ds;
  run.on_failure = [&](Eigen::Index row, const std::string& reason) {
    std::vector<double> values(static_cast<std::size_t>(k));
    for (int c = 0; c < k; ++c) values[static_cast<std::size_t>(c)] = design(row, c);
    out.failures.push_back({row, values, reason});
  };
  const auto results = run_samples(f, design, run);
  std::sort(out.failures.begin(), out.failures.end(),
            [](const FailedRun& a, const FailedRun& b) { return a.row < b.row; });
  out.runs = static_cast<int>(design.rows());
  out.threads = resolved_threads(options.threads, row_of.size());
  for (const Sweep& sweep : sweeps) out.sweeps.push_back({sweep.parameter, {}});
  for (std::size_t r = 0; r < row_of.size(); ++r) {
    SweepRun sr;
    sr.value = sweeps[static_cast<std::size_t>(row_of[r].first)].values[static_cast<std::size_t>(row_of[r].second)];
    const auto& y = results[r];
    sr.ok = y.size() > n_out && (y.size() - n_out) % 4 == 0;
    if (sr.ok) {
      sr.outputs.assign(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n_out));
      const std::size_t points = (y.size() - n_out) / 4;
      auto block = [&](int b) {
        const auto first = y.begin() + static_cast<std::ptrdiff_t>(n_out + b * points);
        return std::vector<double>(first, first + static_cast<std::ptrdiff_t>(points));
      };
      sr.profile.s = block(0);
      sr.profile.x = block(1);
      sr.profile.y = block(2);
      sr.profile.z = block(3);
    } else {
      for (const FailedRun& failure : out.failures)
        if (failure.row == static_cast<Eigen::Index>(r)) sr.reason = failure.reason;
    }
    out.sweeps[static_cast<std::size_t>(row_of[r].first)].runs.push_back(std::move(sr));
  }
  out.wall_time_s = seconds_since(start);
  return out;
}

}  // namespace ancfit
