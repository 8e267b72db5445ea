// Global assembly (assembly.hpp): the elements may be computed on several
// threads; the sums are taken in element order, so the residuals and
// Jacobians are bitwise those of one thread.
#include <catch2/catch.hpp>

#include <cmath>

#include "ancfit/model/assembly.hpp"
#include "ancfit/case/case_io.hpp"
#include "support.hpp"

using namespace ancfit;

TEST_CASE("assembly on several threads is bitwise the assembly on one", "[assembly]") {
  // The tank case with spin, damping, current and gravity, in a bent state.
  const std::string file = std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml";
  const Case c = read_case(file, {"mesh.elements=37", "damping.ratio=0.05"});
  const Model model(c);
  Eigen::VectorXd e = model.state_at_phase(0.4);
  const Eigen::Index n = e.size();
  Eigen::VectorXd edot(n), eddot(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    e(i) += 1e-3 * std::sin(0.7 * static_cast<double>(i));
    edot(i) = 0.01 * std::cos(0.3 * static_cast<double>(i));
    eddot(i) = 0.1 * std::sin(0.2 * static_cast<double>(i));
  }
  const Assembler serial(model, true, 1);
  for (int threads : {2, 3, 8}) {
    const Assembler parallel(model, true, threads);
    Eigen::VectorXd r1, r2;
    Eigen::SparseMatrix<double> j1 = serial.pattern(), j2 = parallel.pattern();
    serial.steady(e, LoadLevel{}, r1, &j1);
    parallel.steady(e, LoadLevel{}, r2, &j2);
    INFO(threads << " threads, steady");
    CHECK(r1.cwiseAbs().maxCoeff() > 0.0);
    CHECK((r1 - r2).cwiseAbs().maxCoeff() == 0.0);
    CHECK(Eigen::MatrixXd(j1 - j2).cwiseAbs().maxCoeff() == 0.0);
    serial.transient(e, edot, eddot, 0.8, 50.0, 1e4, r1, &j1);
    parallel.transient(e, edot, eddot, 0.8, 50.0, 1e4, r2, &j2);
    INFO(threads << " threads, transient");
    CHECK((r1 - r2).cwiseAbs().maxCoeff() == 0.0);
    CHECK(Eigen::MatrixXd(j1 - j2).cwiseAbs().maxCoeff() == 0.0);
    serial.steady(e, LoadLevel{}, r1, nullptr);
    parallel.steady(e, LoadLevel{}, r2, nullptr);
    CHECK((r1 - r2).cwiseAbs().maxCoeff() == 0.0);
  }
}

TEST_CASE("assembled steady Jacobian matches central differences, damping stage included", "[assembly][jacobian]") {
  // dR/de = K + (d omega) C G + omega^2 M G^2 + hydro, on the tank case in a
  // bent, turned state; at the end of the path and half way through the
  // damping stage (LoadLevel::damping = 0.5).
  const std::string file = std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml";
  const Case c = read_case(file, {"mesh.elements=6", "damping.ratio=0.05"});
  const Model model(c);
  Eigen::VectorXd e = model.state_at_phase(0.4);
  for (Eigen::Index i = 0; i < e.size(); ++i) e(i) += 2e-3 * std::sin(0.7 * static_cast<double>(i));
  const Assembler assembler(model, true, 1);
  const auto& free = model.constraints().free_to_full();
  for (const LoadLevel level : {LoadLevel{}, LoadLevel{1.0, 1.0, 1.0, 0.5}}) {
    Eigen::VectorXd residual, plus, minus;
    Eigen::SparseMatrix<double> jacobian = assembler.pattern();
    assembler.steady(e, level, residual, &jacobian);
    const Eigen::MatrixXd exact(jacobian);
    double worst = 0.0;
    for (std::size_t j = 0; j < free.size(); ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(e(free[j])));
      Eigen::VectorXd shifted = e;
      shifted(free[j]) += h;
      assembler.steady(shifted, level, plus, nullptr);
      shifted(free[j]) -= 2.0 * h;
      assembler.steady(shifted, level, minus, nullptr);
      const double scale = exact.col(static_cast<Eigen::Index>(j)).cwiseAbs().maxCoeff();
      for (std::size_t i = 0; i < free.size(); ++i) {
        const double difference = (plus(free[i]) - minus(free[i])) / (2.0 * h);
        worst = std::max(
            worst, std::abs(difference - exact(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j))) / scale);
      }
    }
    INFO("damping factor " << level.damping << ": worst relative column error " << worst);
    CHECK(worst < 5e-8);  // measured 7.9e-9 (was 1e-6)
  }
}
