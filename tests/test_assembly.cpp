// Global assembly (assembly.hpp): the elements may be computed on several
// threads; the sums are taken in element order, so the residuals and
// Jacobians are bitwise those of one thread.
#include <catch2/catch.hpp>

#include <cmath>

#include "ancfit/assembly.hpp"
#include "ancfit/case_io.hpp"
#include "support.hpp"

using namespace ancfit;

TEST_CASE("assembly on several threads is bitwise the assembly on one", "[assembly]") {
  // The tank case with spin, damping, current and gravity, in a bent state.
  const std::string file =
      std::string(ANCFIT_SOURCE_DIR) + "/experiments/osaka/table52_250rpm.toml";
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
