// Tank runs (read, write, check) and the averaging of raw marker tracks,
// including `ancfit average` and `ancfit check RUN.csv`.
#include <catch2/catch.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ancfit/general/random.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/data/tank_data.hpp"
#include "ancfit/general/text_file.hpp"
#include "run_ancfit.hpp"
#include "temp_dir.hpp"

namespace {

using ancfit::InputError;
using ancfit::TankMarker;
using ancfit::TankRun;
using ancfit::test::read_text;
using ancfit::test::Run;
using ancfit::test::run_ancfit;
using ancfit::test::shell_quoted;
using ancfit::test::TempDir;

// The message of the InputError `body` throws ("" if it throws none).
template <class Body>
std::string input_error_of(Body&& body) {
  try {
    body();
  } catch (const InputError& error) {
    return error.what();
  }
  return "";
}

// Exact standard error of the mean of n samples of a stationary AR(1) process
// x_{k+1} = phi x_k + e_k, e_k ~ N(0, innovation^2):
//   Var(mean) = gamma0 / n * (1 + 2 sum_{k=1}^{n-1} (1 - k/n) phi^k),
//   gamma0 = innovation^2 / (1 - phi^2).
double ar1_standard_error(double phi, double innovation, std::size_t n) {
  const double gamma0 = innovation * innovation / (1.0 - phi * phi);
  double sum = 1.0, power = 1.0;
  for (std::size_t k = 1; k < n; ++k) {
    power *= phi;
    if (std::abs(power) < 1e-300) break;
    sum += 2.0 * (1.0 - static_cast<double>(k) / static_cast<double>(n)) * power;
  }
  return std::sqrt(gamma0 / static_cast<double>(n) * sum);
}

// n samples of a stationary AR(1) series (started from its stationary distribution).
std::vector<double> ar1_series(ancfit::SplitMix64& random, double phi, double innovation, std::size_t n) {
  std::vector<double> x(n);
  double value = random.standard_normal() * innovation / std::sqrt(1.0 - phi * phi);
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = value;
    value = phi * value + innovation * random.standard_normal();
  }
  return x;
}

// --------------------------------------------------------------- CLI runs --

// Tracks of `markers` markers sampled every dt from t = 0 to t_end: in the
// steady part (t >= t_steady) marker m sits at (mean_x[m], mean_y[m], z[m])
// with AR(1) noise of correlation phi_x, phi_y; before t_steady it is 0.5 m
// off (a start-up transient the window must leave out).
struct SyntheticTracks {
  std::vector<double> mean_x, mean_y, z, phi_x, phi_y;
  double innovation = 1e-3, dt = 0.01, t_steady = 2.0;
  std::size_t steady_samples = 20000, transient_samples = 200;

  std::string csv(unsigned seed) const {
    ancfit::SplitMix64 random(seed);
    std::vector<std::vector<double>> xs, ys;
    const std::size_t total = steady_samples + transient_samples;
    for (std::size_t m = 0; m < z.size(); ++m) {
      xs.push_back(ar1_series(random, phi_x[m], innovation, total));
      ys.push_back(ar1_series(random, phi_y[m], innovation, total));
    }
    std::string text = "# rpm = 250\n# camera = \"front\"\nt,marker,x,y,z\n";
    char row[200];
    for (std::size_t i = 0; i < total; ++i) {
      const double t = static_cast<double>(i) * dt;
      const double offset = i < transient_samples ? 0.5 : 0.0;
      for (std::size_t m = 0; m < z.size(); ++m) {
        std::snprintf(row, sizeof row, "%.6f,%zu,%.17g,%.17g,%.17g\n", t, m + 1, mean_x[m] + offset + xs[m][i],
                      mean_y[m] + offset + ys[m][i], z[m] + 1e-4 * xs[m][i]);
        text += row;
      }
    }
    return text;
  }
};

SyntheticTracks three_markers() {
  SyntheticTracks tracks;
  tracks.mean_x = {0.010, 0.020, 0.030};
  tracks.mean_y = {-0.005, 0.000, 0.004};
  tracks.z = {1.5, 0.5, 1.0};  // not in depth order in the file
  tracks.phi_x = {0.8, 0.9, 0.0};
  tracks.phi_y = {0.5, 0.8, 0.95};
  return tracks;
}

}  // namespace

// ============================================================ tank runs ==

TEST_CASE("a tank run reads back exactly what was written", "[data]") {
  const TempDir dir;
  TankRun run;
  run.metadata = {{"rpm", "250"}, {"name", "\"osaka 250\""}, {"synthetic", "true"}};
  const std::vector<double> awkward = {0.1 + 0.2, 1.0 / 3.0, 1e-300, -2.5e-7, 3.155, 0.0};
  for (std::size_t i = 0; i < awkward.size(); ++i) {
    TankMarker m;
    m.z = 0.1 * static_cast<double>(i + 1) + 1e-17 * static_cast<double>(i);
    m.x = awkward[i];
    m.y = -awkward[(i + 1) % awkward.size()] * std::sqrt(2.0);
    m.s = m.z + 0.26;
    m.sigma_x = 1e-4 * std::exp(static_cast<double>(i));
    m.sigma_y = 2e-4 / 3.0;
    m.id = i == 2 ? "M,\"3\"" : "M" + std::to_string(i + 1);
    run.markers.push_back(m);
  }
  const auto file = dir.path() / "run.csv";
  ancfit::write_tank_run(run, file);
  const std::string text = read_text(file);
  CHECK(text.rfind("# rpm = 250\n# name = \"osaka 250\"\n# synthetic = true\n"
                   "z,x,y,s,sigma_x,sigma_y,marker\n",
                   0) == 0);

  const TankRun back = ancfit::read_tank_run(file);
  CHECK(back.source == file);
  CHECK(back.metadata == run.metadata);
  REQUIRE(back.markers.size() == run.markers.size());
  CHECK(back.has_sigma());
  for (std::size_t i = 0; i < run.markers.size(); ++i) {
    INFO("marker " << i);
    const TankMarker &a = run.markers[i], &b = back.markers[i];
    CHECK(b.z == a.z);
    CHECK(b.x == a.x);
    CHECK(b.y == a.y);
    CHECK(*b.s == *a.s);
    CHECK(*b.sigma_x == *a.sigma_x);
    CHECK(*b.sigma_y == *a.sigma_y);
    CHECK(b.id == a.id);
    CHECK(b.line == static_cast<int>(5 + i));
  }
  CHECK(back.number("rpm") == 250.0);
  CHECK(back.text("name") == "osaka 250");

  // Without the optional columns, only z, x, y are written.
  TankRun plain;
  plain.markers = {TankMarker{0.5, 0.01, 0.02, {}, {}, {}, "", 0}};
  ancfit::write_tank_run(plain, dir.path() / "plain.csv");
  CHECK(read_text(dir.path() / "plain.csv") == "z,x,y\n0.5,0.01,0.02\n");
  const TankRun plain_back = ancfit::read_tank_run(dir.path() / "plain.csv");
  CHECK_FALSE(plain_back.has_sigma());
  CHECK(plain_back.markers.at(0).id.empty());
  CHECK_FALSE(plain_back.markers.at(0).s.has_value());

  // Some markers with sigma and some without cannot be written.
  TankRun mixed = plain;
  mixed.markers.push_back(TankMarker{0.6, 0.0, 0.0, {}, 1e-3, 1e-3, "", 0});
  CHECK_THROWS_AS(ancfit::write_tank_run(mixed, dir.path() / "mixed.csv"), std::invalid_argument);
}

TEST_CASE("tank-run metadata: '# key = value' lines, anywhere, in order", "[data]") {
  const TempDir dir;
  const auto file = dir.write("meta.csv",
                              "# rpm = 250\n"
                              "# produced by the tracker, v2\n"  // a comment
                              "#current_speed=0.3\n"
                              "# a note with = in it, not a key\n"  // a comment
                              "# site = \"Osaka\"\r\n"
                              "\n"
                              "z, x, y, marker\r\n"
                              "0.5, 0.01, -0.02, 7\n"
                              "# length_in_air = 0.26\n"
                              "1.0, 0.02, -0.01, 8\n");
  const TankRun run = ancfit::read_tank_run(file);
  using Pair = std::pair<std::string, std::string>;
  CHECK(run.metadata ==
        std::vector<Pair>{{"rpm", "250"}, {"current_speed", "0.3"}, {"site", "\"Osaka\""}, {"length_in_air", "0.26"}});
  CHECK(run.number("rpm") == 250.0);
  CHECK(run.number("current_speed") == 0.3);
  CHECK(run.number("length_in_air") == 0.26);
  CHECK(run.text("site") == "Osaka");
  CHECK_FALSE(run.number("nr_percent").has_value());
  CHECK_FALSE(run.text("nr_percent").has_value());
  const std::string not_a_number = input_error_of([&] { (void)run.number("site"); });
  CHECK_THAT(not_a_number,
             Catch::Contains(file.string()) && Catch::Contains("site") && Catch::Contains("expected a number"));
  REQUIRE(run.markers.size() == 2);
  CHECK(run.markers[0].id == "7");
  CHECK(run.markers[0].line == 8);
  CHECK(run.markers[1].line == 10);
  CHECK(run.markers[1].y == -0.01);

  const auto twice = dir.write("twice.csv", "# rpm = 250\nz,x,y\n1,0,0\n# rpm = 300\n");
  CHECK_THAT(input_error_of([&] { ancfit::read_tank_run(twice); }),
             Catch::Contains(twice.string() + ":4:") && Catch::Contains("'rpm'") && Catch::Contains("line 1"));
}

TEST_CASE("every error in a tank run names the file, the line and the column", "[data]") {
  const TempDir dir;
  struct Bad {
    const char* what;
    std::string content;
    std::vector<std::string> expected;  // substrings after "<file>"
  };
  const std::vector<Bad> cases = {
      {"missing required column", "# rpm = 1\nz,x,s\n1,2,3\n", {":2:", "missing column 'y'"}},
      {"duplicate column", "z,x,y,x\n1,2,3,4\n", {":1:", "'x' appears twice"}},
      {"unknown column", "z,x,y,colour\n1,2,3,red\n", {":1:", "unknown column 'colour'"}},
      {"empty column name", "z,x,y,\n1,2,3,4\n", {":1:", "empty column name"}},
      {"non-number", "z,x,y\n1,2,3\n1,abc,3\n", {":3:", "column x", "expected a number", "'abc'"}},
      {"trailing junk", "z,x,y\n1,2,3m\n", {":2:", "column y", "expected a number", "'3m'"}},
      {"empty cell", "z,x,y\n1,,3\n", {":2:", "column x", "empty cell"}},
      {"NaN", "z,x,y\n0.5,nan,3\n", {":2:", "column x", "finite", "'nan'"}},
      {"inf", "z,x,y\n0.5,1,-inf\n", {":2:", "column y", "finite", "'-inf'"}},
      {"overflow", "z,x,y\n1e999,1,1\n", {":2:", "column z", "finite"}},
      {"zero sigma", "z,x,y,sigma_x,sigma_y\n1,2,3,0.1,0\n", {":2:", "column sigma_y", "> 0"}},
      {"negative sigma", "z,x,y,sigma_x,sigma_y\n1,2,3,-0.1,1\n", {":2:", "column sigma_x", "> 0"}},
      {"sigma_x alone", "z,x,y,sigma_x\n1,2,3,0.1\n", {":1:", "sigma_x given without sigma_y"}},
      {"sigma_y alone", "z,x,y,sigma_y\n1,2,3,0.1\n", {":1:", "sigma_y given without sigma_x"}},
      {"duplicate marker id",
       "z,x,y,marker\n1,2,3,A\n2,2,3,B\n3,2,3,A\n",
       {":4:", "column marker", "duplicate marker id 'A'", "line 2"}},
      {"empty marker id", "z,x,y,marker\n1,2,3,\n", {":2:", "column marker", "empty cell"}},
      {"too few cells", "z,x,y\n1,2,3\n1,2\n", {":3:", "fewer cells"}},
      {"too many cells", "z,x,y\n1,2,3,4\n", {":2:", "more cells"}},
      {"unclosed quote", "z,x,y,marker\n1,2,3,\"A\n", {":2:", "not closed"}},
      {"empty file", "", {"no header"}},
      {"metadata only", "# rpm = 250\n", {"no header"}},
      {"header only", "# rpm = 250\nz,x,y\n\n", {":2:", "no data rows"}},
      {"raw tracks", "t,marker,x,y,z\n0,1,0,0,1\n", {":1:", "unknown column 't'", "ancfit average"}},
  };
  for (const Bad& bad : cases) {
    INFO(bad.what);
    const auto file = dir.write(std::string("bad-") + std::to_string(&bad - cases.data()) + ".csv", bad.content);
    const std::string message = input_error_of([&] { ancfit::read_tank_run(file); });
    INFO(message);
    CHECK(message.rfind(file.string(), 0) == 0);
    for (const std::string& part : bad.expected) CHECK_THAT(message, Catch::Contains(part));
  }
  const auto missing = dir.path() / "no-such-run.csv";
  CHECK_THAT(input_error_of([&] { ancfit::read_tank_run(missing); }),
             Catch::Contains(missing.string()) && Catch::Contains("cannot open"));
}

TEST_CASE("a tank run is checked against the pipe it is compared with", "[data]") {
  const TempDir dir;
  const double length = 3.155, in_air = 0.26;  // bottom at z = 2.895 m
  const auto file = dir.write("run.csv", "# rpm = 250\nz,x,y,marker\n0.1,0,0,top\n2.895,0.01,0,bottom\n");
  const TankRun good = ancfit::read_tank_run(file);
  CHECK_NOTHROW(ancfit::check_tank_run_geometry(good, in_air, length, 4));

  const auto above = dir.write("above.csv", "z,x,y,marker\n0.1,0,0,A\n0,0,0,B\n");
  CHECK_THAT(input_error_of([&] { ancfit::check_tank_run_geometry(ancfit::read_tank_run(above), in_air, length, 1); }),
             Catch::StartsWith(above.string() + ":3:") && Catch::Contains("column z") && Catch::Contains("'B'") &&
                 Catch::Contains("above the waterline"));

  const auto below = dir.write("below.csv", "z,x,y\n0.1,0,0\n2.8951,0,0\n");
  CHECK_THAT(input_error_of([&] { ancfit::check_tank_run_geometry(ancfit::read_tank_run(below), in_air, length, 1); }),
             Catch::StartsWith(below.string() + ":3:") && Catch::Contains("column z") &&
                 Catch::Contains("below the bottom") && Catch::Contains("2.895"));

  const auto off = dir.write("off.csv", "z,x,y,s\n0.1,0,0,3.2\n");
  CHECK_THAT(input_error_of([&] { ancfit::check_tank_run_geometry(ancfit::read_tank_run(off), in_air, length, 1); }),
             Catch::StartsWith(off.string() + ":2:") && Catch::Contains("column s"));

  // 2 markers = 4 points: enough for 4 free parameters, not for 5.
  CHECK_THAT(input_error_of([&] { ancfit::check_tank_run_geometry(good, in_air, length, 5); }),
             Catch::StartsWith(file.string()) && Catch::Contains("4 points") && Catch::Contains("5 free parameters"));
}

// ============================================================ averaging ==

TEST_CASE("the standard error of a correlated mean matches the AR(1) exact value", "[data]") {
  ancfit::SplitMix64 random(20240611);
  for (const double phi : {0.0, 0.5, 0.9}) {
    INFO("phi = " << phi);
    const std::size_t n = 200000;
    const double innovation = 0.01;
    const auto series = ar1_series(random, phi, innovation, n);
    const ancfit::SeriesMean stats = ancfit::mean_with_error(series);
    const double exact = ar1_standard_error(phi, innovation, n);
    const double exact_tau = 0.5 * (1.0 + phi) / (1.0 - phi);
    CHECK(stats.samples == n);
    CHECK(stats.window_found);
    CHECK(stats.window >= 5.0 * stats.tau_int);
    CHECK(stats.tau_int == Approx(exact_tau).epsilon(0.25));
    CHECK(stats.sigma == Approx(exact).epsilon(0.25));
    CHECK(std::abs(stats.mean) < 5.0 * exact);
    if (phi == 0.9) {
      // Ignoring the correlation would claim the mean sqrt(19) ~ 4.4 times better known.
      CHECK(stats.naive_sigma < 0.35 * exact);
      CHECK(stats.naive_sigma == Approx(exact / std::sqrt(2.0 * exact_tau)).epsilon(0.1));
    }
  }
}

TEST_CASE("a slowly decorrelating series: the window beyond the direct lags", "[data]") {
  // phi = 0.99: tau_int = 99.5 samples, the window ~500 lags (found by FFT).
  ancfit::SplitMix64 random(11);
  const std::size_t n = 400000;
  const auto series = ar1_series(random, 0.99, 1.0, n);
  const ancfit::SeriesMean stats = ancfit::mean_with_error(series);
  CHECK(stats.window_found);
  CHECK(stats.window > 100);
  CHECK(stats.tau_int == Approx(99.5).epsilon(0.25));
  CHECK(stats.sigma == Approx(ar1_standard_error(0.99, 1.0, n)).epsilon(0.25));
}

TEST_CASE("the correlated standard error is calibrated over many short series", "[data]") {
  // 200 series of 4000 samples with phi = 0.9: (mean - 0) / sigma should
  // scatter with a standard deviation near 1; with the naive sigma near 4.4.
  ancfit::SplitMix64 random(7);
  double sum_sq = 0.0, sum_sq_naive = 0.0;
  const int series_count = 200;
  for (int i = 0; i < series_count; ++i) {
    const auto series = ar1_series(random, 0.9, 1.0, 4000);
    const ancfit::SeriesMean stats = ancfit::mean_with_error(series);
    sum_sq += stats.mean * stats.mean / (stats.sigma * stats.sigma);
    sum_sq_naive += stats.mean * stats.mean / (stats.naive_sigma * stats.naive_sigma);
  }
  const double spread = std::sqrt(sum_sq / series_count);
  const double naive_spread = std::sqrt(sum_sq_naive / series_count);
  CHECK(spread > 0.8);
  CHECK(spread < 1.25);
  CHECK(naive_spread > 3.0);
}

TEST_CASE("mean_with_error: constant, anticorrelated and short series", "[data]") {
  const std::vector<double> constant(50, 0.25);
  const ancfit::SeriesMean flat = ancfit::mean_with_error(constant);
  CHECK(flat.mean == 0.25);
  CHECK(flat.sigma == 0.0);
  CHECK(flat.tau_int == 0.5);

  ancfit::SplitMix64 random(3);
  const auto anti = ar1_series(random, -0.7, 1.0, 50000);
  const ancfit::SeriesMean a = ancfit::mean_with_error(anti);
  CHECK(a.tau_int == 0.5);  // not below independent samples
  CHECK(a.sigma == Approx(a.naive_sigma));

  // A drift never decorrelates within the series: the result says so.
  std::vector<double> drift(400);
  for (std::size_t i = 0; i < drift.size(); ++i)
    drift[i] = 0.01 * static_cast<double>(i) + 0.1 * random.standard_normal();
  const ancfit::SeriesMean w = ancfit::mean_with_error(drift);
  CHECK_FALSE(w.window_found);
  CHECK(w.window == 200);
  CHECK(w.sigma > 5.0 * w.naive_sigma);

  CHECK_THROWS_AS(ancfit::mean_with_error(std::vector<double>{1.0}), std::invalid_argument);
}

TEST_CASE("average_tracks: means, correlated sigma, window, depth order, metadata", "[data]") {
  const TempDir dir;
  const SyntheticTracks synthetic = three_markers();
  const auto file = dir.write("tracks.csv", synthetic.csv(42));
  const double t_start = synthetic.t_steady;
  const TankRun run = ancfit::average_tracks(file, t_start, 0.0);  // to the end

  REQUIRE(run.markers.size() == 3);
  // Sorted by depth: marker 2 (z 0.5), 3 (z 1.0), 1 (z 1.5).
  CHECK(run.markers[0].id == "2");
  CHECK(run.markers[1].id == "3");
  CHECK(run.markers[2].id == "1");
  CHECK(run.has_sigma());
  const std::size_t n = synthetic.steady_samples;
  for (const TankMarker& marker : run.markers) {
    const std::size_t m = std::stoul(marker.id) - 1;
    INFO("marker " << marker.id);
    const double exact_x = ar1_standard_error(synthetic.phi_x[m], synthetic.innovation, n);
    const double exact_y = ar1_standard_error(synthetic.phi_y[m], synthetic.innovation, n);
    CHECK(std::abs(marker.x - synthetic.mean_x[m]) < 5.0 * exact_x);  // the transient is left out
    CHECK(std::abs(marker.y - synthetic.mean_y[m]) < 5.0 * exact_y);
    // z moves with 1e-4 of the x scatter: within 1e-4 of the 5 standard errors
    // allowed for x (measured 3.0e-9 against 1.8e-8; was 1e-6).
    CHECK(marker.z == Approx(synthetic.z[m]).margin(5e-4 * exact_x));
    CHECK(*marker.sigma_x == Approx(exact_x).epsilon(0.25));
    CHECK(*marker.sigma_y == Approx(exact_y).epsilon(0.25));
    CHECK_FALSE(marker.s.has_value());
  }

  CHECK(run.number("rpm") == 250.0);  // copied through
  CHECK(run.text("camera") == "front");
  CHECK(run.text("averaged_from") == file.string());
  CHECK(run.text("window") == "2..201.99");
  CHECK(run.number("samples") == static_cast<double>(n));
  CHECK_FALSE(run.text("samples_max").has_value());
  // The largest tau_int is y of marker 3 (phi = 0.95: tau_int = 19.5).
  CHECK(run.number("tau_int_max").value() == Approx(19.5).epsilon(0.25));
  CHECK(run.text("tau_int_max_at") == "3 y");
  CHECK_FALSE(run.text("note_sigma_floor").has_value());

  // Written and read back as a tank run.
  const auto out = dir.path() / "profile.csv";
  ancfit::write_tank_run(run, out);
  const TankRun back = ancfit::read_tank_run(out);
  CHECK(back.metadata == run.metadata);
  CHECK(back.markers.at(1).x == run.markers.at(1).x);
  CHECK(*back.markers.at(2).sigma_y == *run.markers.at(2).sigma_y);

  // A window that ends early uses fewer samples.
  const TankRun part = ancfit::average_tracks(file, 2.0, 52.0);
  CHECK(part.number("samples") == 5001.0);
  CHECK(part.text("window") == "2..52");
  // Without a window every sample counts, the transient included.
  const TankRun all =
      ancfit::average_tracks(file, -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity());
  CHECK(all.number("samples") == static_cast<double>(n + synthetic.transient_samples));
  CHECK(all.text("window") == "0..201.99");
}

TEST_CASE("average_tracks: zero scatter, optional s, and bad tracks", "[data]") {
  const TempDir dir;
  std::string steady = "# rpm = 200\nt,marker,s,x,y,z\n";
  for (int i = 0; i < 20; ++i) {
    steady += std::to_string(i) + ",A,1.0,0.5," + std::to_string(0.001 * (i % 3)) + ",0.74\n";
    steady += std::to_string(i) + ",B,2.0,0.6,0.1,1.74\n";
  }
  const auto file = dir.write("steady.csv", steady);
  const TankRun run = ancfit::average_tracks(file, 0.0, 0.0);
  REQUIRE(run.markers.size() == 2);
  CHECK(run.markers[0].id == "A");
  CHECK(*run.markers[0].s == 1.0);
  CHECK(run.markers[0].z == 0.74);  // a constant averages to itself exactly
  CHECK(run.markers[1].z == 1.74);
  CHECK(*run.markers[0].sigma_x == ancfit::kSigmaFloor);
  CHECK(*run.markers[0].sigma_y > ancfit::kSigmaFloor);
  CHECK(*run.markers[1].sigma_x == ancfit::kSigmaFloor);
  CHECK(*run.markers[1].sigma_y == ancfit::kSigmaFloor);
  const auto note = run.text("note_sigma_floor");
  REQUIRE(note.has_value());
  CHECK_THAT(*note, Catch::Contains("A x") && Catch::Contains("B x") && Catch::Contains("B y") &&
                        !Catch::Contains("A y") && Catch::Contains("1e-06"));

  struct Bad {
    const char* what;
    std::string content;
    std::vector<std::string> expected;
  };
  std::string few = "t,marker,x,y,z\n";
  for (int i = 0; i < 30; ++i) few += std::to_string(i) + ",A,0,0,1\n";
  for (int i = 0; i < 9; ++i) few += std::to_string(i) + ",B,0,0,1\n";
  std::string duplicate = "t,marker,x,y,z\n";
  for (int i = 0; i < 12; ++i) duplicate += std::to_string(i < 5 ? i : i - 1) + ",A,0,0,1\n";
  const std::vector<Bad> cases = {
      {"fewer than 10 samples", few, {"marker 'B'", "only 9 samples", "at least 10"}},
      {"unknown column", "t,marker,x,y,z,quality\n0,A,0,0,1,9\n", {":1:", "unknown column 'quality'"}},
      {"missing column", "t,marker,x,y\n0,A,0,0\n", {":1:", "missing column 'z'"}},
      {"NaN position", "t,marker,x,y,z\n0,A,0,0,1\n0.1,A,nan,0,1\n", {":3:", "column x", "finite"}},
      {"non-number time", "t,marker,x,y,z\nzero,A,0,0,1\n", {":2:", "column t", "'zero'"}},
      {"empty marker", "t,marker,x,y,z\n0,,0,0,1\n", {":2:", "column marker"}},
      {"duplicate time", duplicate, {":7:", "column t", "marker 'A'", "t = 4", "line 6"}},
      {"header only", "t,marker,x,y,z\n", {":1:", "no data rows"}},
      {"empty", "", {"no header"}},
  };
  for (const Bad& bad : cases) {
    INFO(bad.what);
    const auto path = dir.write("bad-" + std::to_string(&bad - cases.data()) + ".csv", bad.content);
    const std::string message = input_error_of([&] { ancfit::average_tracks(path, 0.0, 0.0); });
    INFO(message);
    CHECK(message.rfind(path.string(), 0) == 0);
    for (const std::string& part : bad.expected) CHECK_THAT(message, Catch::Contains(part));
  }
  // A window that leaves a marker with too few samples names the marker and the window.
  // t = 5..10 holds 6 samples per marker.
  const std::string narrow = input_error_of([&] { ancfit::average_tracks(file, 5.0, 10.0); });
  CHECK_THAT(narrow, Catch::StartsWith(file.string()) && Catch::Contains("marker 'A'") &&
                         Catch::Contains("only 6 samples") && Catch::Contains("[5, 10] s"));
}

// ================================================================== CLI ==

TEST_CASE("ancfit average writes a profile and refuses to overwrite it", "[cli][data]") {
  const TempDir dir;
  SyntheticTracks synthetic = three_markers();
  synthetic.steady_samples = 3000;
  const auto tracks = dir.write("tracks.csv", synthetic.csv(5));
  const auto profile = dir.path() / "profile.csv";
  const std::string arguments =
      "average " + shell_quoted(tracks.string()) + " -o " + shell_quoted(profile.string()) + " --from 2";

  const Run first = run_ancfit(dir, arguments);
  INFO(first.err);
  CHECK(first.status == 0);
  CHECK_THAT(first.out,
             Catch::Contains(profile.string()) && Catch::Contains("3 markers") && Catch::Contains("3000 samples"));
  const TankRun run = ancfit::read_tank_run(profile);
  CHECK(run.markers.size() == 3);
  CHECK(run.has_sigma());
  CHECK(run.text("window") == "2..31.99");

  const std::string before = read_text(profile);
  const Run again = run_ancfit(dir, arguments + " --to 20");
  CHECK(again.status == 2);
  CHECK_THAT(again.err, Catch::Contains(profile.string()) && Catch::Contains("exists") && Catch::Contains("--force"));
  CHECK(read_text(profile) == before);

  const Run forced = run_ancfit(dir, arguments + " --to 20 --force");
  CHECK(forced.status == 0);
  CHECK(ancfit::read_tank_run(profile).text("window") == "2..20");

  const Run backwards = run_ancfit(dir, arguments + " --to 1 --force");
  CHECK(backwards.status == 2);
  CHECK_THAT(backwards.err, Catch::Contains("--to"));

  const auto bad = dir.write("bad-tracks.csv", "t,marker,x,y,z\n0,A,0,0,1\n0.1,A,inf,0,1\n");
  const auto other = dir.path() / "other.csv";
  const Run broken = run_ancfit(dir, "average " + shell_quoted(bad.string()) + " -o " + shell_quoted(other.string()));
  CHECK(broken.status == 2);
  CHECK(broken.err.rfind("ancfit: " + bad.string() + ":3: column x", 0) == 0);
  CHECK(std::count(broken.err.begin(), broken.err.end(), '\n') == 1);
  CHECK_FALSE(std::filesystem::exists(other));

  const Run missing = run_ancfit(
      dir, "average " + shell_quoted((dir.path() / "none.csv").string()) + " -o " + shell_quoted(other.string()));
  CHECK(missing.status == 2);
  CHECK_THAT(missing.err, Catch::Contains("none.csv") && Catch::Contains("cannot open"));

  const Run no_output = run_ancfit(dir, "average " + shell_quoted(tracks.string()));
  CHECK(no_output.status == 2);
  CHECK_THAT(no_output.err, Catch::Contains("-o"));

  const Run help = run_ancfit(dir, "average --help");
  CHECK(help.status == 0);
  CHECK_THAT(help.out, Catch::Contains("ancfit average") && Catch::Contains("--force"));
}

TEST_CASE("ancfit check validates a tank run", "[cli][data]") {
  const TempDir dir;
  const auto good = dir.write("run.csv",
                              "# rpm = 250\nz,x,y,sigma_x,sigma_y,marker\n"
                              "0.5,0.01,0,1e-4,1e-4,1\n1.0,0.02,0,1e-4,1e-4,2\n");
  const Run ok = run_ancfit(dir, "check " + shell_quoted(good.string()));
  CHECK(ok.status == 0);
  CHECK(ok.out == good.string() + ": ok (tank run, 2 markers, rpm = 250, sigma given)\n");

  const auto bare = dir.write("bare.csv", "z,x,y\n0.5,0.01,0\n");
  const Run plain = run_ancfit(dir, "check " + shell_quoted(bare.string()));
  CHECK(plain.status == 0);
  CHECK(plain.out == bare.string() + ": ok (tank run, 1 marker, rpm = not given, sigma not given)\n");

  const auto bad = dir.write("bad.csv", "z,x,y,sigma_x,sigma_y\n0.5,0.01,0,1e-4,-1\n");
  const Run wrong = run_ancfit(dir, "check " + shell_quoted(bad.string()));
  CHECK(wrong.status == 2);
  CHECK(wrong.err == "ancfit: " + bad.string() + ":2: column sigma_y: expected a standard uncertainty > 0 m, got -1\n");

  const auto above = dir.write("above.csv", "z,x,y\n-0.1,0.01,0\n");
  const Run high = run_ancfit(dir, "check " + shell_quoted(above.string()));
  CHECK(high.status == 2);
  CHECK_THAT(high.err, Catch::Contains(above.string() + ":2:") && Catch::Contains("above the waterline"));
}

TEST_CASE("read_text_file names the file it cannot open, a directory too", "[tank_data][text_file]") {
  using ancfit::read_text_file;
  const ancfit::test::TempDir dir;
  CHECK(read_text_file(dir.write("a.txt", "x,y\n1,2\n")) == "x,y\n1,2\n");
  CHECK_THROWS_WITH(read_text_file(dir.path()), dir.path().string() + ": cannot open");
  CHECK_THROWS_WITH(read_text_file(dir.path() / "none.csv"), (dir.path() / "none.csv").string() + ": cannot open");
}
