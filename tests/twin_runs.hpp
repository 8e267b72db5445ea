// Twin experiments over many noise replicates: the tank cases' profiles
// synthesized once, without noise, on 8 times the fit's mesh (no inverse
// crime), then any number of noisy copies written as tank runs.  A truth
// may differ per case (a lift factor that grows with rpm: a misspecified
// twin, whose physics the fit does not free).
#pragma once

#include <filesystem>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ancfit/general/random.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/problem/synthetic.hpp"
#include "ancfit/data/tank_data.hpp"
#include "fixtures.hpp"
#include "temp_dir.hpp"

namespace ancfit::test {

// The fit's mesh of the replicate tests: small, to keep 40 fits fast.
inline constexpr int kTwinFitElements = 30;

// How much finer than the fit a twin's truth is solved (no inverse crime):
// the mesh error of the fit's own mesh then shows as the model's, not as
// an artefact shared by data and fit.
inline constexpr int kTwinRefinement = 8;

// The one way a test makes a tank run to fit: `truth` (the case on the fit's
// mesh, with the true values) solved on `refinement` >= kTwinRefinement times
// its elements, Gaussian noise of sd `noise` from `seed` (synthesize_run's
// draws), the run's metadata recording `overrides` and the fine mesh.
inline TankRun synthesize_twin(const Case& truth, double noise, unsigned seed, std::vector<std::string> overrides = {},
                               int refinement = kTwinRefinement) {
  if (refinement < kTwinRefinement)
    throw std::logic_error("synthesize_twin: the truth must be at least " + std::to_string(kTwinRefinement) +
                           " times finer than the fit, got " + std::to_string(refinement));
  Case fine = truth;
  fine.mesh.auto_elements = false;
  fine.mesh.elements = refinement * truth.mesh.elements;
  overrides.push_back("mesh.elements=" + std::to_string(fine.mesh.elements));
  return synthesize_run(fine, noise, seed, overrides);
}

struct TwinTruth {
  int rpm;
  std::vector<std::string> overrides;  // the truth of this case, e.g. "hydro.fy_scale=1.68"
};

// The shared truth of the demo (fits/demo.toml) at every rpm.
inline std::vector<TwinTruth> exact_truth(std::vector<int> rpms = {200, 250, 300}) {
  std::vector<TwinTruth> truth;
  for (int rpm : rpms)
    truth.push_back({rpm, {"hydro.fy_scale=1.75", "damping.ratio=0.02", "bottom_reaction.nr_percent=22.5"}});
  return truth;
}

// The misspecified twin of issue 21: lift 1.68 / 1.75 / 1.82 at 200 / 250 /
// 300 rpm and drag 5 % above the table.
inline std::vector<TwinTruth> misspecified_truth() {
  return {
      {200, {"hydro.fy_scale=1.68", "hydro.fx_scale=1.05", "damping.ratio=0.02", "bottom_reaction.nr_percent=22.5"}},
      {250, {"hydro.fy_scale=1.75", "hydro.fx_scale=1.05", "damping.ratio=0.02", "bottom_reaction.nr_percent=22.5"}},
      {300, {"hydro.fy_scale=1.82", "hydro.fx_scale=1.05", "damping.ratio=0.02", "bottom_reaction.nr_percent=22.5"}}};
}

class TwinRuns {
 public:
  explicit TwinRuns(std::vector<TwinTruth> truth, double noise = 0.0015) : truth_(std::move(truth)), noise_(noise) {
    for (const TwinTruth& t : truth_) {
      std::vector<std::string> overrides = t.overrides;
      overrides.push_back("mesh.elements=" + std::to_string(kTwinFitElements));
      exact_.push_back(synthesize_twin(read_case(tank_case_file(t.rpm), overrides), 0.0, 0, t.overrides));
    }
  }

  const std::vector<TwinTruth>& truth() const { return truth_; }

  // Replicate `seed`: every case's run with Gaussian noise (sd `noise`, also
  // its sigma columns unless sigma_given is false), written into `dir`;
  // the paths in case order.  `scale` multiplies x and y (1000: millimetres).
  std::vector<std::string> write(const TempDir& dir, unsigned seed, bool sigma_given = true,
                                 double sigma_factor = 1.0) const {
    std::vector<std::string> paths;
    ancfit::SplitMix64 draws(0x9e3779b97f4a7c15ull ^ seed);
    for (std::size_t k = 0; k < exact_.size(); ++k) {
      TankRun run = exact_[k];
      for (TankMarker& m : run.markers) {
        m.x += noise_ * draws.standard_normal();
        m.y += noise_ * draws.standard_normal();
        if (sigma_given) m.sigma_x = m.sigma_y = noise_ * sigma_factor;
      }
      run.set("noise", std::to_string(noise_));
      run.set("seed", std::to_string(seed));
      const auto path = dir.path() / ("run_" + std::to_string(truth_[k].rpm) + "_" + std::to_string(seed) + ".csv");
      write_tank_run(run, path);
      paths.push_back(path.string());
    }
    return paths;
  }

 private:
  std::vector<TwinTruth> truth_;
  double noise_;
  std::vector<TankRun> exact_;
};

// The demo's three parameters (fits/demo.toml) as [[parameter]] tables;
// `fy_scope` "per-case" frees the lift per run.
inline std::string demo_parameters(const std::string& fy_scope = "shared", double nr_upper = 60.0) {
  std::ostringstream t;
  t << "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.5\nlower = 0.5\nupper = 3.0\nscope = \"" << fy_scope
    << "\"\n"
    << "[[parameter]]\nname = \"damping.ratio\"\ninitial = 0.03\nlower = 0.001\nupper = 0.2\ntransform = \"log\"\n"
    << "[[parameter]]\nname = \"bottom_reaction.nr_percent\"\ninitial = 20.0\nlower = 0.0\nupper = " << nr_upper
    << "\n";
  return t.str();
}

// The demo's parameters with fy_scale per case and the drag factor free:
// the variant that holds the misspecified twin's physics.
inline std::string per_case_lift_with_drag_parameters() {
  return demo_parameters("per-case") +
         "[[parameter]]\nname = \"hydro.fx_scale\"\ninitial = 1.0\nlower = 0.5\nupper = 2.0\n";
}

// A fit file over `data` (one per rpm of `truth`, in order) on the fit's mesh.
inline std::filesystem::path write_twin_fit(const TempDir& dir, const std::string& name,
                                            const std::vector<TwinTruth>& truth, const std::vector<std::string>& data,
                                            const std::string& parameters, const std::string& extra = "") {
  std::ostringstream t;
  t << "name = \"twin\"\n";
  for (std::size_t k = 0; k < truth.size(); ++k)
    t << "[[case]]\nfile = \"" << tank_case_file(truth[k].rpm) << "\"\ndata = \"" << data[k]
      << "\"\nset = [\"mesh.elements=" << kTwinFitElements << "\"]\n";
  t << parameters << "\n" << extra << "\n";
  return dir.write(name, t.str());
}

}  // namespace ancfit::test
