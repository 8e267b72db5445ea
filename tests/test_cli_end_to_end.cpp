// `ancfit synth`, `ancfit fit` and `ancfit simulate --check-stability` end to
// end through the binary (issue 10), each against an independent reference:
// simulate's own profile and the noise statistics for synth, a twin
// experiment on a finer mesh than the fit's (no inverse crime) for fit, and
// the closed-form whirl of an internally damped spinning beam for the
// stability check.
#include <catch2/catch.hpp>

#include <boost/math/distributions/students_t.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/data/tank_data.hpp"
#include "run_ancfit.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using ancfit::test::read_text;
using ancfit::test::Run;
using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;

namespace {

using ancfit::test::kSource;

// A 20.2 m pipe hanging in air from a clamped top, 0.25 m of it above the
// "waterline", a tip load to the side: 199 marker depths, 0.1 to 19.9 m.
const std::string kHanging = R"(name = "hanging"
[pipe]
length = 20.2
outer_diameter = 0.02
inner_diameter = 0.016
density = 2000.0
flooded = false
[material]
model = "hookean"
youngs_modulus = 1.0e9
poisson_ratio = 0.3
[environment]
gravity = 9.81
water_density = 0.0
length_in_air = 0.25
[hydro]
model = "none"
[boundary]
top = "clamped"
bottom = "free"
[[load]]
kind = "point"
s = 20.2
force = [0.3, -0.1, 0.0]
[mesh]
elements = 8
)";

// The rows of a CSV (after `#` lines and the header) as numbers by column name.
std::map<std::string, std::vector<double>> read_columns(const fs::path& file, std::string* header = nullptr) {
  std::istringstream in(read_text(file));
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (names.empty()) {
      names = cells;
      if (header) *header = line;
      continue;
    }
    REQUIRE(cells.size() == names.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      char* end = nullptr;
      const double value = std::strtod(cells[i].c_str(), &end);
      if (end != cells[i].c_str()) columns[names[i]].push_back(value);
    }
  }
  return columns;
}

// Linear interpolation of column `value` at `z` along the increasing `zs`.
double interpolate(const std::vector<double>& zs, const std::vector<double>& values, double z) {
  const auto upper = std::upper_bound(zs.begin(), zs.end(), z);
  REQUIRE(upper != zs.begin());
  REQUIRE(upper != zs.end());
  const std::size_t i = static_cast<std::size_t>(upper - zs.begin());
  const double w = (z - zs[i - 1]) / (zs[i] - zs[i - 1]);
  return (1.0 - w) * values[i - 1] + w * values[i];
}

struct Sample {
  double mean = 0.0, sd = 0.0;
};
Sample statistics(const std::vector<double>& v) {
  Sample s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / static_cast<double>(v.size() - 1));
  return s;
}
double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  const Sample sa = statistics(a), sb = statistics(b);
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += (a[i] - sa.mean) * (b[i] - sb.mean);
  return sum / (static_cast<double>(a.size() - 1) * sa.sd * sb.sd);
}

}  // namespace

TEST_CASE("ancfit synth writes the model at markers every 0.1 m below the waterline and says so", "[cli][synth]") {
  const TempDir dir;
  const fs::path case_file = dir.write("hanging.toml", kHanging);
  const std::string c = shell_quoted(case_file.string());
  const fs::path exact = dir.path() / "exact.csv";
  Run run = run_ancfit(dir, "synth " + c + " -o " + shell_quoted(exact.string()) +
                                " --noise 0 --seed 1 --set pipe.density=2100 --set damping.ratio=0.03");
  INFO(run.err);
  REQUIRE(run.status == 0);
  // The same case through simulate: the profile every 1 mm and the bottom.
  const fs::path profile = dir.path() / "profile.csv";
  const fs::path summary = dir.path() / "summary.json";
  run = run_ancfit(dir, "simulate " + c + " -o " + shell_quoted(profile.string()) + " --summary " +
                            shell_quoted(summary.string()) +
                            " --ds 0.001 --no-mesh-error --quiet --set pipe.density=2100 --set damping.ratio=0.03");
  REQUIRE(run.status == 0);

  // The metadata: synthetic, the noise, the seed, the overrides and the values used.
  const ancfit::TankRun tank = ancfit::read_tank_run(exact);
  CHECK(tank.text("synthetic") == "true");
  CHECK(tank.number("noise") == 0.0);
  CHECK(tank.number("seed") == 1.0);
  CHECK(tank.text("set_0") == "pipe.density=2100");
  CHECK(tank.text("set_1") == "damping.ratio=0.03");
  CHECK(tank.number("true.damping.ratio") == 0.03);
  // A Hookean pipe: its E and nu, not the hyperelastic c10, c01 (0 for it).
  CHECK(tank.number("true.material.youngs_modulus") == 1.0e9);
  CHECK(tank.number("true.material.poisson_ratio") == 0.3);
  CHECK(tank.number("true.material.shear_modulus").value() == Approx(1.0e9 / 2.6).epsilon(1e-14));
  CHECK_FALSE(tank.text("true.material.c10").has_value());
  CHECK_FALSE(tank.text("true.material.c01").has_value());
  CHECK(tank.number("length_in_air") == 0.25);
  CHECK(tank.text("case") == case_file.string());
  CHECK_FALSE(tank.has_sigma());  // no noise, no sigma columns

  // Markers at 0.1, 0.2, ... m of depth below the waterline, down to the
  // deformed bottom (global z = depth; the top is at -length_in_air).
  const double bottom_z = nlohmann::json::parse(read_text(summary))["bottom_z"].get<double>();
  const auto expected_count = static_cast<std::size_t>(std::floor(bottom_z / 0.1));
  INFO("bottom at z = " << bottom_z << " m");
  REQUIRE(expected_count == 199);
  REQUIRE(tank.markers.size() == expected_count);
  auto columns = read_columns(profile);
  const std::vector<double>& zs = columns["z"];
  REQUIRE(zs.front() == -0.25);
  // Linear interpolation between rows 1 mm apart is good to a quarter of the
  // largest second difference of the profile (h^2 |x''| / 8, twice over).
  double curvature = 0.0;
  for (const char* name : {"x", "y"})
    for (std::size_t i = 1; i + 1 < columns[name].size(); ++i)
      curvature = std::max(curvature, std::abs(columns[name][i + 1] - 2.0 * columns[name][i] + columns[name][i - 1]));
  double worst = 0.0;
  for (std::size_t k = 0; k < tank.markers.size(); ++k) {
    const ancfit::TankMarker& m = tank.markers[k];
    CHECK(std::abs(m.z - 0.1 * static_cast<double>(k + 1)) < 1e-12);
    CHECK(m.id == "M" + std::to_string(k + 1));
    worst = std::max({worst, std::abs(m.x - interpolate(zs, columns["x"], m.z)),
                      std::abs(m.y - interpolate(zs, columns["y"], m.z))});
    REQUIRE(m.s.has_value());
    CHECK(std::abs(*m.s - interpolate(zs, columns["s"], m.z)) < 1e-9);
  }
  INFO("largest difference from simulate's profile " << worst << " m, interpolation bound " << curvature / 4.0 << " m");
  CHECK(worst < curvature / 4.0 + 1e-12);
  CHECK(std::abs(tank.markers.back().x) > 0.5);  // a profile with something to compare
}

TEST_CASE("ancfit synth: one seed one file and Gaussian noise of the sigma asked for", "[cli][synth]") {
  const TempDir dir;
  const std::string c = shell_quoted(dir.write("hanging.toml", kHanging).string());
  const double sigma = 0.002;
  const auto synth = [&](const std::string& name, const std::string& noise, int seed) {
    const fs::path file = dir.path() / name;
    const Run run = run_ancfit(dir, "synth " + c + " -o " + shell_quoted(file.string()) + " --noise " + noise +
                                        " --seed " + std::to_string(seed));
    INFO(run.err);
    REQUIRE(run.status == 0);
    return file;
  };
  const fs::path exact = synth("exact.csv", "0", 7);
  const fs::path a = synth("a.csv", "0.002", 7), b = synth("b.csv", "0.002", 7), other = synth("c.csv", "0.002", 8);
  CHECK(read_text(a) == read_text(b));
  CHECK(read_text(a) != read_text(other));

  const ancfit::TankRun truth = ancfit::read_tank_run(exact), noisy = ancfit::read_tank_run(a),
                        reseeded = ancfit::read_tank_run(other);
  CHECK(noisy.number("noise") == sigma);
  CHECK(noisy.number("seed") == 7.0);
  REQUIRE(noisy.markers.size() == truth.markers.size());
  REQUIRE(reseeded.markers.size() == truth.markers.size());
  std::vector<double> noise, noise_x, noise_y, next, previous, noise_other;
  for (std::size_t k = 0; k < truth.markers.size(); ++k) {
    const ancfit::TankMarker &m = noisy.markers[k], &t = truth.markers[k];
    CHECK(m.z == t.z);
    CHECK(m.s == t.s);
    CHECK(m.sigma_x == sigma);
    CHECK(m.sigma_y == sigma);
    noise_x.push_back(m.x - t.x);
    noise_y.push_back(m.y - t.y);
    noise.push_back(m.x - t.x);
    noise.push_back(m.y - t.y);
    noise_other.push_back(reseeded.markers[k].x - t.x);
    noise_other.push_back(reseeded.markers[k].y - t.y);
  }
  for (std::size_t i = 1; i < noise.size(); ++i) previous.push_back(noise[i - 1]), next.push_back(noise[i]);
  // n = 398 draws: the mean within 4 standard errors of 0, the standard
  // deviation within 4 of its own (sd of s / sigma ~ 1/sqrt(2(n-1))), and no
  // correlation beyond 4/sqrt(n): x with y, a draw with the next, one seed with another.
  const double n = static_cast<double>(noise.size());
  const Sample all = statistics(noise), x = statistics(noise_x), y = statistics(noise_y);
  INFO("n = " << n << ": mean " << all.mean << " m, sd " << all.sd << " m (x " << x.sd << ", y " << y.sd
              << ") for sigma " << sigma << " m");
  CHECK(std::abs(all.mean) < 4.0 * sigma / std::sqrt(n));
  CHECK(std::abs(all.sd / sigma - 1.0) < 4.0 / std::sqrt(2.0 * (n - 1.0)));
  for (const Sample& half : {x, y}) {
    CHECK(std::abs(half.mean) < 4.0 * sigma / std::sqrt(n / 2.0));
    CHECK(std::abs(half.sd / sigma - 1.0) < 4.0 / std::sqrt(n - 2.0));
  }
  CHECK(std::abs(correlation(noise_x, noise_y)) < 4.0 / std::sqrt(n / 2.0));
  CHECK(std::abs(correlation(previous, next)) < 4.0 / std::sqrt(n));
  CHECK(std::abs(correlation(noise, noise_other)) < 4.0 / std::sqrt(n));
  // A sigma 10 times too small or too large would fail by far: the noise is
  // added to the model, not in place of it.
  CHECK(statistics(noise_other).sd > 0.5 * sigma);
}

TEST_CASE("ancfit fit end to end: a twin experiment synthesized on 8 times the mesh of the fit", "[cli][fit][twin]") {
  // Truth fy_scale = 1.75 and damping ratio 0.03 on 160 elements, 1 mm noise;
  // the fit on 20 elements (mesh error 0.05 sigma) from neutral starts.
  const TempDir dir;
  const std::string tank = kSource + "/experiments/osaka/table52_250rpm.toml";
  const double truth[] = {1.75, 0.03};
  const fs::path data = dir.path() / "twin.csv";
  Run run = run_ancfit(dir, "synth " + shell_quoted(tank) + " -o " + shell_quoted(data.string()) +
                                " --noise 0.001 --seed 11 --set mesh.elements=160"
                                " --set hydro.fy_scale=1.75 --set damping.ratio=0.03");
  INFO(run.err);
  REQUIRE(run.status == 0);
  const fs::path fit = dir.write("twin.toml", "name = \"e2e-twin\"\n[[case]]\nfile = \"" + tank +
                                                  "\"\ndata = \"twin.csv\"\nset = [\"mesh.elements=20\"]\n" + R"(
[[parameter]]
name = "hydro.fy_scale"
initial = 1.0
lower = 0.5
upper = 3.0
[[parameter]]
name = "damping.ratio"
initial = 0.01
lower = 0.001
upper = 0.2
transform = "log"
)");
  const fs::path out = dir.path() / "out";
  run = run_ancfit(dir,
                   "fit " + shell_quoted(fit.string()) + " -o " + shell_quoted(out.string()) + " --no-plots --quiet");
  INFO(run.out << run.err);
  REQUIRE(run.status == 0);
  CHECK_THAT(run.out, Catch::Contains("fit 'e2e-twin': converged"));

  const ancfit::TankRun measured = ancfit::read_tank_run(data);
  const int n = 2 * static_cast<int>(measured.markers.size());
  const auto result = nlohmann::json::parse(read_text(out / "result.json"));
  CHECK(result["converged"] == true);
  CHECK(result["sigma_convention"] == "given");
  CHECK(result["n"] == n);
  CHECK(result["dof"] == n - 2);
  const auto& parameters = result["parameters"];
  REQUIRE(parameters.size() == 2);
  const char* names[] = {"hydro.fy_scale", "damping.ratio"};
  const double initial[] = {1.0, 0.01}, lower[] = {0.5, 0.001}, upper[] = {3.0, 0.2};
  double estimate[2], error[2];
  // The t-based 95 % interval, the quantile from Boost (in log p for the log transform).
  const double t = boost::math::quantile(boost::math::students_t(n - 2), 0.975);
  for (int j = 0; j < 2; ++j) {
    const auto& p = parameters[j];
    INFO(names[j]);
    CHECK(p["name"] == names[j]);
    CHECK(p["case"].is_null());
    CHECK(p["initial"] == initial[j]);
    CHECK(p["lower"] == lower[j]);
    CHECK(p["upper"] == upper[j]);
    estimate[j] = p["estimate"].get<double>();
    error[j] = p["std_error"].get<double>();
    REQUIRE(error[j] > 0.0);
    const double log_half = t * error[j] / estimate[j];
    const double ci[2] = {j == 0 ? estimate[j] - t * error[j] : estimate[j] * std::exp(-log_half),
                          j == 0 ? estimate[j] + t * error[j] : estimate[j] * std::exp(log_half)};
    CHECK(p["ci95"][0].get<double>() == Approx(ci[0]).epsilon(1e-12));
    CHECK(p["ci95"][1].get<double>() == Approx(ci[1]).epsilon(1e-12));
    // The truth within 3.5 standard errors (measured 0.08 and 0.18 on 160 elements; 0.9 and 0.7 on 120).
    INFO("estimate " << estimate[j] << " +- " << error[j] << ", truth " << truth[j] << ": "
                     << (estimate[j] - truth[j]) / error[j] << " standard errors");
    CHECK(std::abs(estimate[j] - truth[j]) < 3.5 * error[j]);
    CHECK(result["identifiability"]["identifiable"][j] == true);
  }
  // Jointly: the Mahalanobis distance of the truth, chi-square with 2 degrees
  // of freedom, under its 99.9 % point 13.8 (measured 0.039; 0.85 on 120).
  const auto& covariance = result["covariance"];
  const double c00 = covariance[0][0], c01 = covariance[0][1], c11 = covariance[1][1];
  CHECK(std::sqrt(c00) == Approx(error[0]).epsilon(1e-12));
  CHECK(std::sqrt(c11) == Approx(error[1]).epsilon(1e-12));
  CHECK(result["correlation"][0][1].get<double>() == Approx(c01 / std::sqrt(c00 * c11)).epsilon(1e-12));
  CHECK(result["correlation"][1][0] == result["correlation"][0][1]);
  CHECK(result["correlation"][0][0].get<double>() == Approx(1.0).epsilon(1e-14));
  const double d0 = estimate[0] - truth[0], d1 = estimate[1] - truth[1];
  const double mahalanobis = (c11 * d0 * d0 - 2.0 * c01 * d0 * d1 + c00 * d1 * d1) / (c00 * c11 - c01 * c01);
  INFO("Mahalanobis distance squared " << mahalanobis);
  CHECK(mahalanobis < 13.8);
  const auto& singular = result["identifiability"]["singular_values"];
  REQUIRE(singular.size() == 2);
  CHECK(singular[0].get<double>() >= singular[1].get<double>());
  CHECK(singular[1].get<double>() > 0.0);
  CHECK(result["identifiability"]["condition_number"].get<double>() ==
        Approx(singular[0].get<double>() / singular[1].get<double>()).epsilon(1e-12));
  REQUIRE(result["identifiability"]["statements"].size() >= 1);
  CHECK(result["identifiability"]["statements"][0].is_string());

  // profiles.csv: the measured markers as read, and the objective is the sum
  // of the squared weighted residuals in it.
  std::string header;
  auto profiles = read_columns(out / "profiles.csv", &header);
  CHECK_THAT(header, Catch::StartsWith("case,z,x_measured,y_measured,x_model,y_model"));
  REQUIRE(profiles["z"].size() == measured.markers.size());
  double ssr = 0.0, peak = 0.0;
  for (std::size_t k = 0; k < measured.markers.size(); ++k) {
    CHECK(profiles["z"][k] == measured.markers[k].z);
    CHECK(profiles["x_measured"][k] == measured.markers[k].x);
    CHECK(profiles["y_measured"][k] == measured.markers[k].y);
    ssr += std::pow((profiles["x_measured"][k] - profiles["x_model"][k]) / 0.001, 2) +
           std::pow((profiles["y_measured"][k] - profiles["y_model"][k]) / 0.001, 2);
    peak = std::max({peak, std::abs(profiles["x_model"][k]), std::abs(profiles["y_model"][k])});
  }
  CHECK(result["objective"].get<double>() == Approx(ssr).epsilon(1e-9));
  // The SSR of a right model and right sigmas is chi-square with n - 2 dof.
  CHECK(std::abs(ssr - (n - 2)) < 4.0 * std::sqrt(2.0 * (n - 2)));

  // The calibrated case: the fitted values written in, and re-simulated at
  // the markers it reproduces the fitted profile.
  const fs::path calibrated = out / "calibrated" / "osaka-table52-250rpm.toml";
  REQUIRE(fs::exists(calibrated));
  const ancfit::Case exported = ancfit::read_case(calibrated);
  CHECK(ancfit::get_parameter(exported, "hydro.fy_scale") == estimate[0]);
  CHECK(ancfit::get_parameter(exported, "damping.ratio") == estimate[1]);
  CHECK(exported.mesh.elements == 20);
  const fs::path replay = dir.path() / "replay.csv";
  run = run_ancfit(
      dir, "synth " + shell_quoted(calibrated.string()) + " -o " + shell_quoted(replay.string()) + " --noise 0");
  REQUIRE(run.status == 0);
  const ancfit::TankRun again = ancfit::read_tank_run(replay);
  REQUIRE(again.markers.size() == measured.markers.size());
  double difference = 0.0;
  for (std::size_t k = 0; k < again.markers.size(); ++k) {
    CHECK(again.markers[k].z == profiles["z"][k]);
    difference = std::max({difference, std::abs(again.markers[k].x - profiles["x_model"][k]),
                           std::abs(again.markers[k].y - profiles["y_model"][k])});
  }
  INFO("re-simulated: largest difference " << difference << " m of " << peak << " m");
  CHECK(difference <= 1e-9 * peak);
  run = run_ancfit(dir, "simulate " + shell_quoted(calibrated.string()) + " -o " +
                            shell_quoted((dir.path() / "p.csv").string()) + " --quiet");
  CHECK(run.status == 0);

  const std::string report = read_text(out / "report.md");
  CHECK_THAT(report, Catch::Contains("hydro.fy_scale") && Catch::Contains("damping.ratio"));

  // Exit statuses: an existing result is refused, --force repeats the fit
  // to the same numbers.
  run = run_ancfit(dir,
                   "fit " + shell_quoted(fit.string()) + " -o " + shell_quoted(out.string()) + " --no-plots --quiet");
  CHECK(run.status == 2);
  run = run_ancfit(
      dir, "fit " + shell_quoted(fit.string()) + " -o " + shell_quoted(out.string()) + " --no-plots --quiet --force");
  CHECK(run.status == 0);
  const auto repeated = nlohmann::json::parse(read_text(out / "result.json"));
  CHECK(repeated["parameters"] == result["parameters"]);
}

TEST_CASE("ancfit simulate --check-stability: whirl of an internally damped pipe above its critical speed",
          "[cli][stability][unsanitized]") {
  // A dry pipe, top clamped, bottom guided (clamped-clamped in bending), no
  // gravity, no water: its only damping is the internal one, which drives
  // forward whirl above the first bending frequency omega_1.  One mode with
  // Kelvin-Voigt damping gamma, in the fixed frame, q = x + i y:
  //   q'' + gamma omega_1^2 (q' - i Omega q) + omega_1^2 q = 0,
  // so q = a1 e^{l1 t} + a2 e^{l2 t} with l the roots of
  //   l^2 + gamma omega_1^2 l + omega_1^2 (1 - i gamma Omega) = 0,
  // started at rest from its deflection.  The check's amplification (the
  // largest |q| over the last third of the run over that over the first)
  // follows from it with the check's own run length and time step.
  const TempDir dir;
  const std::string pipe = R"(name = "whirl"
[pipe]
length = 3.155
outer_diameter = 0.01905
inner_diameter = 0.01588
density = 2160.0
flooded = false
[material]
model = "hookean"
youngs_modulus = 0.640e9
poisson_ratio = 0.3
[damping]
ratio = 0.1
reference_frequency = "clamped-clamped"
[environment]
gravity = 0.0
water_density = 0.0
[hydro]
model = "none"
[boundary]
top = "clamped"
bottom = "guided"
[mesh]
elements = 8
)";
  const std::string c = shell_quoted(dir.write("whirl.toml", pipe).string());
  const double pi = std::numbers::pi, length = 3.155, xi = 0.1, h = 0.002;
  const double inertia = pi / 64.0 * (std::pow(0.01905, 4) - std::pow(0.01588, 4));
  const double area = pi / 4.0 * (std::pow(0.01905, 2) - std::pow(0.01588, 2));
  const double omega_1 = std::pow(4.730040745 / length, 2) * std::sqrt(0.640e9 * inertia / (2160.0 * area));
  const double gamma = 2.0 * xi / omega_1;  // xi at omega_1, split uniform

  const auto expected_amplification = [&](double spin) {
    using complex = std::complex<double>;
    const complex b = gamma * omega_1 * omega_1, c0 = omega_1 * omega_1 * complex(1.0, -gamma * spin);
    const complex root = std::sqrt(b * b - 4.0 * c0);
    const complex l1 = (-b + root) / 2.0, l2 = (-b - root) / 2.0;
    const complex a1 = -l2 / (l1 - l2), a2 = l1 / (l1 - l2);  // q(0) = 1, q'(0) = 0
    const double duration = std::max(5.0 * 2.0 * pi / spin, 6.0 * pi / omega_1);
    std::vector<double> q;  // after each step while the time is short of the duration
    for (int step = 1; (step - 1) * h < duration; ++step)
      q.push_back(std::abs(a1 * std::exp(l1 * (step * h)) + a2 * std::exp(l2 * (step * h))));
    const std::size_t third = q.size() / 3;
    return *std::max_element(q.end() - static_cast<std::ptrdiff_t>(third), q.end()) /
           *std::max_element(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(third));
  };
  const auto check = [&](double rpm, const std::string& extra = "") {
    const fs::path summary = dir.path() / "summary.json";
    const Run run = run_ancfit(
        dir, "simulate " + c + " -o " + shell_quoted((dir.path() / "p.csv").string()) + " --summary " +
                 shell_quoted(summary.string()) +
                 " --check-stability --no-mesh-error --quiet --force --set drive.rpm=" + std::to_string(rpm) + extra);
    INFO(run.err);
    REQUIRE(run.status == 0);
    CHECK_THAT(run.out, Catch::Contains("stability: "));
    const auto json = nlohmann::json::parse(read_text(summary));
    CHECK(json["omega_b"].get<double>() == Approx(omega_1).epsilon(1e-8));
    return json["stability"];
  };

  // The verdict is the eigenvalues' (modal_stability.hpp): the rightmost is
  // mode 1's forward whirl l1 (measured 1.9e-4 |l1| from it at 8 elements).
  const auto check_eigenvalues = [&](const nlohmann::json& stability, double rpm, int unstable_count,
                                     const char* method = "eigenvalues") {
    using complex = std::complex<double>;
    const double spin = rpm * pi / 30.0;
    const complex b = gamma * omega_1 * omega_1, c0 = omega_1 * omega_1 * complex(1.0, -gamma * spin);
    const complex l1 = (-b + std::sqrt(b * b - 4.0 * c0)) / 2.0;
    CHECK(stability["method"] == method);
    CHECK(stability["unstable_eigenvalues"] == unstable_count);
    const auto& rightmost = stability["rightmost_eigenvalues_per_s"];
    REQUIRE(rightmost.size() >= 2);
    const complex computed(rightmost[0][0].get<double>(), std::abs(rightmost[0][1].get<double>()));
    INFO(rpm << " rpm: rightmost eigenvalue " << computed << ", closed form " << l1);
    CHECK(std::abs(computed - complex(l1.real(), std::abs(l1.imag()))) < 5e-4 * std::abs(l1));
  };

  // 200 rpm = 2.76 omega_1: forward whirl grows at 1.27 /s; the check's
  // windows both see it alone (measured 1.2e-4 from the closed form).
  const auto unstable = check(200.0);
  const double expected_unstable = expected_amplification(200.0 * pi / 30.0);
  INFO("200 rpm: amplification " << unstable["amplification"] << ", closed form " << expected_unstable);
  CHECK(unstable["verdict"] == "unstable");
  CHECK(unstable["transient_verdict"] == "unstable");
  check_eigenvalues(unstable, 200.0, 4);  // above omega_1 and, by 0.25 %, omega_2
  CHECK(unstable["amplification"].get<double>() == Approx(expected_unstable).epsilon(6e-4));
  CHECK(unstable["growth_rate_per_s"].get<double>() ==
        Approx(std::log(expected_unstable) / (2.0 / 3.0 * unstable["duration_s"].get<double>())).epsilon(3e-4));

  // 60 rpm = 0.83 omega_1: both whirls decay; the first window's maximum is
  // the start, where the higher modes of the kick (left out of the one-mode
  // reference) still stand (measured 1.2 %).
  const auto stable = check(60.0);
  const double expected_stable = expected_amplification(60.0 * pi / 30.0);
  INFO("60 rpm: amplification " << stable["amplification"] << ", closed form " << expected_stable);
  CHECK(stable["verdict"] == "stable");
  CHECK(stable["transient_verdict"] == "stable");
  check_eigenvalues(stable, 60.0, 0);
  CHECK(stable["amplification"].get<double>() == Approx(expected_stable).epsilon(0.03));

  // 80 elements (954 free coordinates) lie above the dense limit: the
  // slowest roots by Arnoldi.  Of the 12 asked for, 6 come back (both whirls
  // of modes 1 and 2, and mode 1's backward pair): the roots beyond mode 2's
  // backward pair are a cluster of equal real ones at -1/gamma = -37.93 1/s
  // that Arnoldi cannot split, so the count shrinks by quarters (12, 9, 6)
  // until it converges (the dense roots: test_modal_stability).
  const auto arnoldi = check(200.0, " --set mesh.elements=80 --stability-roots 12");
  CHECK(arnoldi["verdict"] == "unstable");
  CHECK(arnoldi["eigenvalue_roots"] == 6);
  CHECK(arnoldi["eigenvalue_coverage_per_s"].get<double>() == Approx(20.9145).epsilon(1e-4));
  check_eigenvalues(arnoldi, 200.0, 4, "slowest eigenvalues");
  const Run refused = run_ancfit(dir, "simulate " + c + " -o " + shell_quoted((dir.path() / "q.csv").string()) +
                                          " --check-stability --stability-roots -1 --quiet");
  CHECK(refused.status == 2);
  CHECK_THAT(refused.err, Catch::Contains("--stability-roots: expected a count >= 0 (0: enough to reach "
                                          "past the spin), got -1"));
  CHECK_FALSE(fs::exists(dir.path() / "q.csv"));
}

TEST_CASE(
    "ancfit simulate --check-stability: a damping path that stops short says how the motion "
    "about its last point behaves",
    "[cli][stability][unsanitized]") {
  // The 1423 m pipe at 60 elements, its damping path cut after 7 points:
  // between its first two folds (damping factor 0.0487), where one real
  // root has crossed into Re > 0 (test_modal_stability: 4.789 /s).
  const TempDir dir;
  const std::string file = std::string(ANCFIT_SOURCE_DIR) + "/experiments/fullscale/fullscale_1423m.toml";
  const fs::path profile = dir.path() / "p.csv";
  const Run run = run_ancfit(dir, "simulate " + shell_quoted(file) + " -o " + shell_quoted(profile.string()) +
                                      " --check-stability --no-mesh-error --quiet --set mesh.elements=60"
                                      " --set solver.max_path_points=7");
  INFO(run.err);
  CHECK(run.status == 3);
  CHECK_THAT(run.err, Catch::Contains("solver.max_path_points = 7 reached") &&
                          Catch::Contains("at the path's last point (damping factor 0.04868") &&
                          Catch::Contains("1 turning points passed") &&
                          Catch::Contains("unstable by eigenvalues (roots with Re > 0: 1), rightmost 4.789"));
  CHECK_FALSE(fs::exists(profile));
}
