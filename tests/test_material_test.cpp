// Material-test data beside the tank runs (issue 11 part 4,
// docs/calibration.md "Material-test data"): the laws' uniaxial and
// equibiaxial nominal stress, its exact derivatives, the reader, and the
// joint fit that identifies c10 and c01 separately.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <optional>
#include <sstream>

#include "fixtures.hpp"
#include "ancfit/case/case_io.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/problem/synthetic.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/fem/homogeneous_stress.hpp"
#include "ancfit/model/material.hpp"
#include "ancfit/fit/fit.hpp"
#include "ancfit/fit/fit_report.hpp"
#include "ancfit/problem/material_test.hpp"
#include "ancfit/general/errors.hpp"
#include "run_ancfit.hpp"
#include "support.hpp"
#include "temp_dir.hpp"
#include "twin_runs.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

using ancfit::test::kSource;

// The tank pipe's material (experiments/osaka/table52_*.toml): E = 0.640 GPa,
// nu = 0.46, c01 fraction 0.2 -> c10 = 87.67 MPa, c01 = 21.92 MPa, K = 12.2 mu.
MaterialSpec tank_material(MaterialModel law = MaterialModel::MooneyRivlin) {
  Case c;
  set_material(c, law, 0.640e9, 0.46, 0.2);
  fill_small_strain_moduli(c.material);
  return c.material;
}

std::vector<double> stretch_grid() {  // 0.7, 0.8, ..., 2.0
  std::vector<double> out;
  for (int i = 0; i <= 13; ++i) out.push_back(0.7 + 0.1 * i);
  return out;
}

// Green strain (Voigt) of principal stretches along x, y, z.
Vector6 principal_strain(double a, double b, double c) {
  Vector6 e = Vector6::Zero();
  e << 0.5 * (a * a - 1.0), 0.5 * (b * b - 1.0), 0.5 * (c * c - 1.0), 0.0, 0.0, 0.0;
  return e;
}

std::string statements(const FitResult& r) {
  std::string s;
  for (const auto& x : r.uncertainty.statements) s += x + " | ";
  return s;
}

bool says_only_sum(const FitResult& r) {
  for (const auto& s : r.uncertainty.statements)
    if (s.find("only material.c10 + material.c01 is determined") != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("material test: the homogeneous stress is the law's own 3-D stress at zero lateral stress",
          "[material_test]") {
  // Hookean only to stretch 1.2: St. Venant-Kirchhoff with nu = 0.46 carries
  // a bar only to stretch^2 < 1 + 1/nu (stretch 1.78), a sheet in
  // equibiaxial tension to stretch^2 < 1 + (1 - nu) / (2 nu) (stretch 1.26).
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    const MaterialSpec material = tank_material(law);
    const auto three_d = make_material(material);
    for (HomogeneousTest test : {HomogeneousTest::Uniaxial, HomogeneousTest::Equibiaxial}) {
      double worst_lateral = 0.0, worst_stress = 0.0;
      for (double l : stretch_grid()) {
        if (law == MaterialModel::Hookean && l > 1.25) continue;
        const HomogeneousStress h = homogeneous_stress(material, test, l);
        const double m = h.lateral_stretch;
        const Vector6 e = test == HomogeneousTest::Uniaxial ? principal_strain(l, m, m) : principal_strain(l, l, m);
        Vector6 s;
        three_d->stress(e, s, nullptr);
        const double scale = std::abs(l * s(0)) + 1.0;
        worst_lateral = std::max(worst_lateral, std::abs(s(2)) / scale);
        if (test == HomogeneousTest::Uniaxial) worst_lateral = std::max(worst_lateral, std::abs(s(1)) / scale);
        if (l != 1.0) worst_stress = std::max(worst_stress, std::abs(h.nominal_stress / (l * s(0)) - 1.0));
        CHECK(h.newton_iterations <= 8);
      }
      INFO(to_string(law) << " " << to_string(test) << ": lateral S / P up to " << worst_lateral
                          << ", P against l S_11 of the 3-D law up to " << worst_stress);
      // Measured at most 4.5e-15 and 5.6e-16: round-off.
      CHECK(worst_lateral < 1e-12);
      CHECK(worst_stress < 1e-12);
    }
  }
}

TEST_CASE("material test: nearly incompressible Mooney-Rivlin approaches 2 (l - l^-2)(c10 + c01 / l)",
          "[material_test]") {
  MaterialSpec material = tank_material();
  const double shear = 2.0 * (material.c10 + material.c01);
  for (double ratio : {12.2, 1e4}) {  // the tank pipe's K / mu, then nearly incompressible
    material.bulk_modulus = ratio * shear;
    double worst = 0.0;
    for (double l : stretch_grid()) {
      if (l == 1.0) continue;
      const double closed = 2.0 * (l - 1.0 / (l * l)) * (material.c10 + material.c01 / l);
      const double p = homogeneous_stress(material, HomogeneousTest::Uniaxial, l).nominal_stress;
      worst = std::max(worst, std::abs(p / closed - 1.0));
    }
    INFO("K = " << ratio << " mu: largest relative deviation from the incompressible closed form " << worst);
    if (ratio > 1e3) {
      // Measured 8.1e-5 (deviation ~ mu / K): the finite bulk modulus, not error.
      CHECK(worst < 3e-4);
    } else {
      // Measured 0.055: at K = 12 mu the lateral stretch is far from l^-1/2;
      // the incompressible formula would be a 5.5 % model error.
      CHECK(worst > 0.03);
    }
  }
  // Equibiaxial, incompressible: P = 2 (l - l^-5)(c10 + c01 l^2).
  material.bulk_modulus = 1e4 * shear;
  double worst = 0.0;
  for (double l : {0.8, 1.2, 1.5, 2.0}) {
    const double closed = 2.0 * (l - std::pow(l, -5.0)) * (material.c10 + material.c01 * l * l);
    worst = std::max(
        worst, std::abs(homogeneous_stress(material, HomogeneousTest::Equibiaxial, l).nominal_stress / closed - 1.0));
  }
  INFO("equibiaxial: largest relative deviation " << worst);
  CHECK(worst < 1.5e-3);  // measured 4.3e-4: the larger pressure of the biaxial state, over K
}

TEST_CASE("material test: the element under uniaxial stretch 0.7 to 2.0 carries the analytic force",
          "[material_test][statics]") {
  // The 1.3-stretch test of test_statics.cpp over the material test's range,
  // against the compressible uniaxial stress (the tank pipe's K = 12.2 mu,
  // where the incompressible formula is 7.6 % off at stretch 2).
  for (MaterialModel law : {MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    Case c = bare_pipe(4);
    c.material = tank_material(law);
    c.boundary = {EndCondition::Pinned, EndCondition::Guided};
    const double length = c.pipe.length;
    double worst = 0.0;
    for (double l : {0.7, 0.85, 1.3, 1.6, 2.0}) {
      const double force = homogeneous_stress(c.material, HomogeneousTest::Uniaxial, l).nominal_stress * area(c);
      c.loads = {point_load(length, {0.0, 0.0, force})};
      const double stretch = node_coordinates(solve(c), c.mesh.elements)(2) / length;
      worst = std::max(worst, std::abs(stretch / l - 1.0));
      INFO(to_string(law) << ": stretch " << stretch << " under the force of stretch " << l);
      CHECK(stretch == Approx(l).epsilon(1e-10));
    }
    INFO(to_string(law) << ": largest relative stretch difference " << worst);
    // Measured 2.4e-15 (mooney-rivlin), 5.1e-12 (neo-hookean): the cured
    // element's homogeneous bar is the uniaxial state itself.
    CHECK(worst < 1e-10);
  }
}

TEST_CASE("material test: exact derivatives of the nominal stress against central differences",
          "[material_test][jacobian]") {
  for (MaterialModel law : {MaterialModel::Hookean, MaterialModel::NeoHookean, MaterialModel::MooneyRivlin}) {
    const MaterialSpec material = tank_material(law);
    for (HomogeneousTest test : {HomogeneousTest::Uniaxial, HomogeneousTest::Equibiaxial}) {
      double worst = 0.0;
      for (double l : {0.7, 0.9, 1.2, 1.6, 2.0}) {
        if (law == MaterialModel::Hookean && l > 1.25) continue;
        const HomogeneousStress h = homogeneous_stress(material, test, l);
        const std::array<double, 3> k = law_constants(material);
        for (int i = 0; i < (law == MaterialModel::Hookean ? 2 : 3); ++i) {
          const double step = 1e-5 * std::abs(k[i]);
          std::array<double, 3> plus = k, minus = k;
          plus[i] += step, minus[i] -= step;
          MaterialSpec mp = material, mm = material;
          set_law_constants(mp, plus);
          set_law_constants(mm, minus);
          const double central =
              (homogeneous_stress(mp, test, l).nominal_stress - homogeneous_stress(mm, test, l).nominal_stress) /
              (2.0 * step);
          // Relative to the stress scale |P| / |k_i|: the derivative may be ~0 (c01 of neo-Hookean).
          const double scale = std::abs(h.nominal_stress) / std::abs(k[i]) + 1e-300;
          worst = std::max(worst, std::abs(h.d_stress_d_constants[i] - central) / scale);
          if (law == MaterialModel::NeoHookean && i == 1) CHECK(h.d_stress_d_constants[1] == 0.0);
        }
      }
      INFO(to_string(law) << " " << to_string(test) << ": exact against central, up to " << worst
                          << " of |P| / |constant|");
      CHECK(worst < 5e-9);  // measured up to 6.9e-10: the O(h^2) and round-off of the differences
    }
  }
}

TEST_CASE("material test: the reader checks the file and names the line", "[material_test][errors]") {
  TempDir dir;
  const auto good =
      dir.write("ok.csv", "# lab = synthetic\nstretch, nominal_stress, sigma\n0.8,-1e6,1e4\n1.5,2e6,2e4\n");
  const MaterialTestData data = read_material_test(good);
  REQUIRE(data.points.size() == 2);
  CHECK(data.test == HomogeneousTest::Uniaxial);
  CHECK(data.points[1].nominal_stress == 2e6);
  CHECK(data.points[1].line == 4);
  const auto biaxial = dir.write("bi.csv", "# kind = equibiaxial\nstretch,nominal_stress,sigma\n1.2,1e6,1e4\n");
  CHECK(read_material_test(biaxial).test == HomogeneousTest::Equibiaxial);
  CHECK(read_material_test(biaxial, HomogeneousTest::Equibiaxial).test == HomogeneousTest::Equibiaxial);

  const auto fails = [&](const std::string& name, const std::string& text, const std::string& expected,
                         std::optional<HomogeneousTest> kind = std::nullopt) {
    const auto file = text.empty() ? dir.path() / name : dir.write(name, text);
    try {
      read_material_test(file, kind);
      FAIL("no error for " << name);
    } catch (const InputError& error) {
      INFO(error.what());
      CHECK(std::string(error.what()).find(file.string()) != std::string::npos);
      CHECK(std::string(error.what()).find(expected) != std::string::npos);
    }
  };
  fails("header.csv", "stretch,stress,sigma\n1.1,1,1\n", ":1: unknown column 'stress'");
  fails("missing_column.csv", "stretch,nominal_stress\n1.1,1\n", ":1: missing column 'sigma'");
  fails("negative.csv", "stretch,nominal_stress,sigma\n1.1,1,1\n-0.5,1,1\n",
        ":3: column stretch: expected a stretch > 0");
  fails("sigma.csv", "stretch,nominal_stress,sigma\n1.1,1,0\n",
        ":2: column sigma: expected a standard uncertainty > 0");
  fails("nan.csv", "stretch,nominal_stress,sigma\n1.1,nan,1\n", ":2: column nominal_stress");
  fails("text.csv", "stretch,nominal_stress,sigma\n1.1,abc,1\n", ":2: column nominal_stress");
  fails("empty.csv", "# only a comment\nstretch,nominal_stress,sigma\n", ":2: no data rows");
  fails("kind.csv", "# kind = shear\nstretch,nominal_stress,sigma\n1.1,1,1\n", ":1: metadata 'kind'");
  fails("conflict.csv", "\n# kind = equibiaxial\nstretch,nominal_stress,sigma\n1.1,1,1\n",
        ":2: metadata 'kind': the file says", HomogeneousTest::Uniaxial);
  fails("absent.csv", "", "absent.csv");

  // Written and read back exactly.
  MaterialTestData synthetic =
      synthesize_material_test(tank_material(), HomogeneousTest::Uniaxial, stretch_grid(), 0.01, 7);
  write_material_test(synthetic, dir.path() / "synthetic.csv");
  const MaterialTestData back = read_material_test(dir.path() / "synthetic.csv");
  REQUIRE(back.points.size() == synthetic.points.size());
  for (std::size_t i = 0; i < back.points.size(); ++i) {
    CHECK(back.points[i].stretch == synthetic.points[i].stretch);
    CHECK(back.points[i].nominal_stress == synthetic.points[i].nominal_stress);
    CHECK(back.points[i].sigma == synthetic.points[i].sigma);
  }
}

namespace {

// One tank run at 250 rpm synthesized on 80 elements (the fit's 10 x 8: no
// inverse crime), 1.5 mm noise, and the lab test of the same material.
struct MaterialTwin {
  TempDir dir;
  std::filesystem::path run, lab;
  MaterialSpec truth;
  std::string case_file = kSource + "/experiments/osaka/table52_250rpm.toml";
  std::vector<std::string> fit_set = {"hydro.fy_scale=1.75", "damping.ratio=0.02", "bottom_reaction.nr_percent=22.5",
                                      "mesh.elements=10"};
  MaterialTwin() {
    const Case c = read_case(case_file, fit_set);
    truth = c.material;
    run = dir.path() / "run_250.csv";
    write_tank_run(test::synthesize_twin(c, 0.0015, 11, fit_set), run);
    lab = dir.path() / "uniaxial.csv";
    write_material_test(synthesize_material_test(truth, HomogeneousTest::Uniaxial, stretch_grid(), 0.01, 5), lab);
    write_material_test(synthesize_material_test(truth, HomogeneousTest::Equibiaxial, {0.8, 1.2, 1.5, 1.8}, 0.01, 6),
                        dir.path() / "equibiaxial.csv");
  }
  // fy_scale, c10, c01 free; `material_test`: the [[material_test]] table or "".
  std::filesystem::path fit(const std::string& name, const std::string& material_test,
                            const std::string& parameters = "") const {
    std::ostringstream t;
    t << "name = \"material-twin\"\n[[case]]\nfile = \"" << case_file << "\"\ndata = \"" << run.string()
      << "\"\nset = [";
    for (const auto& s : fit_set) t << "\"" << s << "\", ";
    t << "]\n";
    if (parameters.empty())
      t << "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.6\nlower = 0.5\nupper = 3.0\n"
        << "[[parameter]]\nname = \"material.c10\"\ninitial = " << 1.2 * truth.c10 << "\nlower = " << 0.2 * truth.c10
        << "\nupper = " << 5.0 * truth.c10 << "\n"
        << "[[parameter]]\nname = \"material.c01\"\ninitial = " << 0.8 * truth.c01 << "\nlower = " << 0.1 * truth.c01
        << "\nupper = " << 10.0 * truth.c01 << "\n";
    else
      t << parameters;
    t << material_test;
    return dir.write(name, t.str());
  }
};

}  // namespace

TEST_CASE("material test: the fit's material block has the exact Jacobian", "[material_test][jacobian][fit]") {
  const MaterialTwin twin;
  const std::string block =
      "[[material_test]]\ndata = \"uniaxial.csv\"\nweight = 2.0\n"
      "[[material_test]]\ndata = \"equibiaxial.csv\"\nkind = \"equibiaxial\"\n";
  const double mu = 2.0 * (twin.truth.c10 + twin.truth.c01);
  std::ostringstream reparameterized;
  reparameterized << "[[parameter]]\nname = \"material.shear_modulus\"\ninitial = " << 1.1 * mu
                  << "\nlower = " << 0.3 * mu << "\nupper = " << 3.0 * mu << "\ntransform = \"log\"\n"
                  << "[[parameter]]\nname = \"material.c01_fraction\"\ninitial = 0.3\nlower = 0.0\nupper = 0.95\n"
                  << "[[parameter]]\nname = \"material.bulk_modulus\"\ninitial = " << 1.1 * twin.truth.bulk_modulus
                  << "\nlower = " << 0.1 * twin.truth.bulk_modulus << "\nupper = " << 10.0 * twin.truth.bulk_modulus
                  << "\n";
  for (const std::string& parameters : {std::string(), reparameterized.str()}) {
    const FitProblem problem(read_fit_spec(twin.fit("jacobian.toml", block, parameters)));
    REQUIRE(problem.num_material_residuals() == 14 + 4);
    REQUIRE(problem.material_tests()[1].data.test == HomogeneousTest::Equibiaxial);
    std::vector<double> p;
    for (const auto& fp : problem.parameters()) p.push_back(fp.initial);
    double worst = 0.0;
    for (int t = 0; t < 2; ++t)
      for (int j = 0; j < problem.num_parameters(); ++j) {
        Eigen::VectorXd r;
        Eigen::MatrixXd jacobian;
        problem.material_test_residuals(t, p, r, &jacobian);
        const double h = 1e-6 * std::abs(p[j]);
        std::vector<double> plus = p, minus = p;
        plus[j] += h, minus[j] -= h;
        Eigen::VectorXd rp, rm;
        problem.material_test_residuals(t, plus, rp, nullptr);
        problem.material_test_residuals(t, minus, rm, nullptr);
        const Eigen::VectorXd central = (rp - rm) / (2.0 * h);
        // Per unit relative change of the parameter, against the block's scale.
        const double error = (jacobian.col(j) - central).norm() * std::abs(p[j]) / (r.norm() + 1.0);
        INFO("test " << t << ", " << problem.parameters()[j].label << ": |exact - central| " << error);
        worst = std::max(worst, error);
        if (problem.parameters()[j].name == "hydro.fy_scale") CHECK(jacobian.col(j).norm() == 0.0);
      }
    INFO("largest difference " << worst);
    CHECK(worst < 1e-7);  // measured 1.4e-8 / 2.2e-8: the central differences' own error
  }
}

TEST_CASE("material test: with the lab's uniaxial test c10 and c01 are identified separately",
          "[material_test][fit][identifiability][twin]") {
  const MaterialTwin twin;
  // The tank run alone: only c10 + c01 (the existing statement).
  const FitProblem tank_only(read_fit_spec(twin.fit("tank.toml", "")));
  const FitResult alone = run_fit(tank_only, test::quiet<FitOptions>());
  INFO("tank only: " << statements(alone));
  CHECK(says_only_sum(alone));
  CHECK_FALSE(alone.uncertainty.identifiable[1]);
  CHECK_FALSE(alone.uncertainty.identifiable[2]);

  const FitProblem joint(read_fit_spec(twin.fit("joint.toml", "[[material_test]]\ndata = \"uniaxial.csv\"\n")));
  REQUIRE(joint.num_residuals() == tank_only.num_residuals() + 14);
  const FitResult both = run_fit(joint, test::quiet<FitOptions>());
  INFO("joint: " << statements(both));
  CHECK(both.best.converged);
  CHECK_FALSE(says_only_sum(both));
  CHECK(both.uncertainty.n == joint.num_residuals());
  const double truth[] = {1.75, twin.truth.c10, twin.truth.c01};
  for (int j = 0; j < 3; ++j) {
    const double se = both.uncertainty.std_error(j);
    const double z = (both.best.values[j] - truth[j]) / se;
    INFO(joint.parameters()[j].name << " = " << both.best.values[j] << " +- " << se << " (truth " << truth[j] << ", "
                                    << z << " SE)");
    CHECK(both.uncertainty.identifiable[j]);
    CHECK(std::isfinite(se));
    CHECK(std::abs(z) < 3.0);
  }
  // The material block's objective is in the split, and the rest is the tank's.
  REQUIRE(both.material_test_objective.size() == 1);
  CHECK(both.case_objective[0] + both.material_test_objective[0] == Approx(both.best.objective).epsilon(1e-12));
  const nlohmann::json j = fit_result_json(joint, both);
  REQUIRE(j.contains("material_tests"));
  CHECK(j["material_tests"][0]["n"] == 14);
  CHECK(j["material_tests"][0]["kind"] == "uniaxial");
  CHECK(j["n"] == joint.num_residuals());
  CHECK_FALSE(fit_result_json(tank_only, alone).contains("material_tests"));

  // NLopt's gradient (2 J^T r over the whole residual vector, material rows
  // included) reaches the same optimum; c10 and c01 in log, as a gradient
  // method needs for parameters of 1e7 Pa next to fy_scale ~ 1.
  std::ostringstream logs;
  logs << "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.6\nlower = 0.5\nupper = 3.0\n"
       << "[[parameter]]\nname = \"material.c10\"\ninitial = " << 1.2 * twin.truth.c10
       << "\nlower = " << 0.2 * twin.truth.c10 << "\nupper = " << 5.0 * twin.truth.c10 << "\ntransform = \"log\"\n"
       << "[[parameter]]\nname = \"material.c01\"\ninitial = " << 0.8 * twin.truth.c01
       << "\nlower = " << 0.1 * twin.truth.c01 << "\nupper = " << 10.0 * twin.truth.c01 << "\ntransform = \"log\"\n";
  const FitProblem nlopt(read_fit_spec(
      twin.fit("nlopt.toml",
               "[[material_test]]\ndata = \"uniaxial.csv\"\n[solver]\nbackend = \"nlopt\"\nalgorithm = \"LD_LBFGS\"\n",
               logs.str())));
  const FitResult by_nlopt = run_fit(nlopt, test::quiet<FitOptions>());
  INFO("ceres " << both.best.objective << ", nlopt LD_LBFGS " << by_nlopt.best.objective << ", relative difference "
                << by_nlopt.best.objective / both.best.objective - 1.0);
  CHECK(by_nlopt.best.objective == Approx(both.best.objective).epsilon(1e-12));  // measured 1.9e-14
}

TEST_CASE("material test: bad fit-file tables and files exit 2 through the binary, naming file and line",
          "[material_test][errors][cli]") {
  const MaterialTwin twin;
  const auto run = [&](const std::string& name, const std::string& block, const std::string& expected) {
    const auto fit = twin.fit(name, block);
    const Run r = run_ancfit(twin.dir, "fit " + shell_quoted(fit.string()) + " -o " +
                                           shell_quoted((twin.dir.path() / ("out_" + name)).string()) + " --quiet");
    INFO(name << ": exit " << r.status << ", stderr: " << r.err);
    CHECK(r.status == 2);
    CHECK(r.err.find(expected) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(twin.dir.path() / ("out_" + name) / "result.json"));
  };
  twin.dir.write("bad_header.csv", "stretch,stress,sigma\n1.1,1,1\n");
  twin.dir.write("negative.csv", "stretch,nominal_stress,sigma\n1.1,1e6,1e4\n-1.2,1e6,1e4\n");
  run("header.toml", "[[material_test]]\ndata = \"bad_header.csv\"\n",
      (twin.dir.path() / "bad_header.csv").string() + ":1: unknown column 'stress'");
  run("negative.toml", "[[material_test]]\ndata = \"negative.csv\"\n",
      (twin.dir.path() / "negative.csv").string() + ":3: column stretch: expected a stretch > 0");
  run("missing.toml", "[[material_test]]\ndata = \"no_such.csv\"\n", "material_test.0.data: no such file");
  run("kind.toml", "[[material_test]]\ndata = \"uniaxial.csv\"\nkind = \"shear\"\n",
      "material_test.0.kind: expected one of");
  run("weight.toml", "[[material_test]]\ndata = \"uniaxial.csv\"\nweight = -1\n",
      "material_test.0.weight: expected a number > 0");
  run("key.toml", "[[material_test]]\ndata = \"uniaxial.csv\"\nsigma = 1\n", "material_test.0.sigma: unknown key");

  // St. Venant-Kirchhoff with nu = 0.46 carries a bar only to stretch 1.78
  // (stretch^2 < 1 + 1/nu): the test's 1.8 on line 21 (8 metadata lines, the
  // header, then 0.7, 0.8, ...) is an input error before the fit starts.
  // What the material block needs of the rest of the fit file.
  const auto refused = [&](const FitSpec& spec, const std::string& expected) {
    try {
      const FitProblem problem(spec);
      FAIL("no error, expected " << expected);
    } catch (const InputError& error) {
      INFO(error.what());
      CHECK(std::string(error.what()).find("material_test: " + expected) != std::string::npos);
    }
  };
  const std::string block = "[[material_test]]\ndata = \"uniaxial.csv\"\n";
  refused(
      read_fit_spec(twin.fit("no_material.toml", block,
                             "[[parameter]]\nname = \"hydro.fy_scale\"\ninitial = 1.6\nlower = 0.5\nupper = 3.0\n")),
      "no free material parameter");
  {
    // Tank runs without sigma (noise-free): the blocks could not be weighed.
    write_tank_run(test::synthesize_twin(read_case(twin.case_file, twin.fit_set), 0.0, 1, twin.fit_set),
                   twin.dir.path() / "no_sigma.csv");
    FitSpec spec = read_fit_spec(twin.fit("no_sigma.toml", block));
    spec.cases[0].data = twin.dir.path() / "no_sigma.csv";
    refused(spec, "the tank runs give no sigma_x/sigma_y");
  }

  FitSpec spec = read_fit_spec(twin.fit("hookean.toml", "[[material_test]]\ndata = \"uniaxial.csv\"\n",
                                        "[[parameter]]\nname = \"material.youngs_modulus\"\ninitial = 0.64e9\n"
                                        "lower = 0.1e9\nupper = 2e9\n"));
  MaterialSpec hookean;  // as the law comparison gives it (FitCaseSpec::material)
  hookean.model = MaterialModel::Hookean;
  hookean.youngs_modulus = 0.640e9;
  hookean.poisson_ratio = 0.46;
  spec.cases[0].material = hookean;
  try {
    const FitProblem problem(spec);
    FAIL("no error for a hookean bar stretched to 2");
  } catch (const InputError& error) {
    const std::string what = error.what();
    INFO(what);
    CHECK(what.find(twin.lab.string() + ":21: hookean law: no lateral stretch") != std::string::npos);
    CHECK(what.find("the law cannot describe this test") != std::string::npos);
  }
}

namespace {

const std::string kShippedTest = kSource + "/experiments/materials/teflon_uniaxial_synthetic.csv";

// The shipped synthetic test: the tank cases' material (table52_*.toml),
// 14 stretches 0.7-2.0, 1 % noise, seed 2026.
MaterialTestData shipped_synthetic_test() {
  const Case c = read_case(kSource + "/experiments/osaka/table52_250rpm.toml");
  MaterialTestData data = synthesize_material_test(c.material, HomogeneousTest::Uniaxial, stretch_grid(), 0.01, 2026);
  data.metadata.insert(data.metadata.begin(),
                       {"note", "SYNTHETIC: the table52 cases' Mooney-Rivlin material, not a measurement"});
  return data;
}

}  // namespace

// Hidden: writes the shipped file (build/ancfit_tests "[.generate-material-test]").
TEST_CASE("material test: generate the shipped synthetic uniaxial test", "[.generate-material-test]") {
  std::filesystem::create_directories(std::filesystem::path(kShippedTest).parent_path());
  write_material_test(shipped_synthetic_test(), kShippedTest);
}

TEST_CASE("material test: the shipped synthetic test and fit file read, and the file is what it says",
          "[material_test][shipped]") {
  const MaterialTestData shipped = read_material_test(kShippedTest);
  const MaterialTestData expected = shipped_synthetic_test();
  REQUIRE(shipped.points.size() == expected.points.size());
  for (std::size_t i = 0; i < shipped.points.size(); ++i) {
    CHECK(shipped.points[i].stretch == expected.points[i].stretch);
    CHECK(shipped.points[i].nominal_stress == expected.points[i].nominal_stress);
    CHECK(shipped.points[i].sigma == expected.points[i].sigma);
  }
  const FitProblem problem(read_fit_spec(kSource + "/fits/demo_material.toml"));
  REQUIRE(problem.material_tests().size() == 1);
  CHECK(problem.num_material_residuals() == 14);
}
