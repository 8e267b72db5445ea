// Material-test data (material_test.hpp): reading and writing the lab's
// CSV, synthetic tests, and the weighted residuals of the fit's material
// block.  The reading follows the tank runs' (data/tank_data.cpp): the file
// is read whole, fast-cpp-csv-parser splits header and rows, parse_number
// converts the cells, and every error names the file and line.
#include "ancfit/problem/material_test.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/random.hpp"
#include "ancfit/general/text_file.hpp"
#include "general/csv_reader.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

constexpr const char* kColumns = "columns stretch, nominal_stress, sigma";

// The line of the "# key = ..." metadata line (0 when not found).
unsigned metadata_line(const std::string& text, const std::string& key) {
  unsigned line = 1;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::string_view row = trim_cell(std::string_view(text).substr(start, end - start));
    if (!row.empty() && row.front() == '#') {
      row = trim_cell(row.substr(1));
      if (row.substr(0, key.size()) == key && trim_cell(row.substr(key.size())).substr(0, 1) == "=") return line;
    }
    start = end + 1;
    ++line;
  }
  return 0;
}

HomogeneousTest test_named(const std::string& name, const std::string& where_text) {
  if (name == "uniaxial") return HomogeneousTest::Uniaxial;
  if (name == "equibiaxial") return HomogeneousTest::Equibiaxial;
  throw InputError(where_text + "expected \"uniaxial\" or \"equibiaxial\", got " + shown_cell(name));
}

}  // namespace

MaterialTestData read_material_test(const fs::path& path, std::optional<HomogeneousTest> kind) {
  const std::string text = read_text_file(path);
  MaterialTestData data;
  data.source = path;
  data.metadata = parse_metadata(text, path);
  data.test = kind.value_or(HomogeneousTest::Uniaxial);
  for (const auto& [key, value] : data.metadata) {
    if (key != "kind") continue;
    const unsigned line = metadata_line(text, "kind");
    std::string name = value;
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
    const HomogeneousTest in_file = test_named(name, where(path, line) + "metadata 'kind': ");
    if (kind && *kind != in_file)
      throw InputError(where(path, line) + "metadata 'kind': the file says \"" + to_string(in_file) +
                       "\", the fit file's kind = \"" + to_string(*kind) + "\"");
    data.test = in_file;
  }

  QuotedCsvReader<3> reader(path.string(), text.data(), text.data() + text.size());
  try {
    reader.read_header(io::ignore_no_column, "stretch", "nominal_stress", "sigma");
  } catch (...) {
    rethrow_csv_error(path, reader.get_file_line(), kColumns);
  }
  const unsigned header_line = reader.get_file_line();
  for (;;) {
    char *stretch = nullptr, *stress = nullptr, *sigma = nullptr;
    bool got = false;
    try {
      got = reader.read_row(stretch, stress, sigma);
    } catch (...) {
      rethrow_csv_error(path, reader.get_file_line(), kColumns);
    }
    if (!got) break;
    const unsigned line = reader.get_file_line();
    MaterialTestPoint point;
    point.line = static_cast<int>(line);
    point.stretch = parse_number(stretch, path, line, "stretch");
    point.nominal_stress = parse_number(stress, path, line, "nominal_stress");
    point.sigma = parse_number(sigma, path, line, "sigma");
    if (!(point.stretch > 0.0))
      throw InputError(where(path, line) +
                       "column stretch: expected a stretch > 0 (1 is the "
                       "unloaded specimen, < 1 compression), got " +
                       format_number(point.stretch));
    if (!(point.sigma > 0.0))
      throw InputError(where(path, line) + "column sigma: expected a standard uncertainty > 0 Pa, got " +
                       format_number(point.sigma));
    data.points.push_back(point);
  }
  if (data.points.empty())
    throw InputError(where(path, header_line) +
                     "no data rows after the header (expected at least one stretch, nominal_stress, sigma)");
  return data;
}

void write_material_test(const MaterialTestData& data, const fs::path& path) {
  std::string out;
  bool kind_written = false;
  for (const auto& [key, value] : data.metadata) {
    if (!is_metadata_key(key) || value.find_first_of("\r\n") != std::string::npos)
      throw std::invalid_argument("write_material_test: metadata '" + key + "' is not one line of key = value");
    if (key == "kind") kind_written = true;
    out.append("# ").append(key).append(" = ").append(key == "kind" ? to_string(data.test) : value).append("\n");
  }
  if (!kind_written) out.append("# kind = ").append(to_string(data.test)).append("\n");
  out += "stretch,nominal_stress,sigma\n";
  for (const MaterialTestPoint& p : data.points) {
    if (!std::isfinite(p.stretch) || !std::isfinite(p.nominal_stress) || !std::isfinite(p.sigma))
      throw std::invalid_argument("write_material_test: a value is not finite");
    out += format_exact(p.stretch) + "," + format_exact(p.nominal_stress) + "," + format_exact(p.sigma) + "\n";
  }
  write_file_atomically(path, out);
}

MaterialTestData synthesize_material_test(const MaterialSpec& material, HomogeneousTest test,
                                          const std::vector<double>& stretches, double relative_noise, unsigned seed) {
  MaterialTestData data;
  data.test = test;
  data.metadata = {{"synthetic", "true"},
                   {"law", to_string(material.model)},
                   {"relative_noise", format_exact(relative_noise)},
                   {"seed", std::to_string(seed)}};
  const std::array<double, 3> constants = law_constants(material);
  const char* names[3] = {"c10", "c01", "bulk_modulus"};
  if (material.model == MaterialModel::Hookean) names[0] = "youngs_modulus", names[1] = "poisson_ratio";
  for (int i = 0; i < (material.model == MaterialModel::Hookean ? 2 : 3); ++i)
    data.metadata.emplace_back(std::string("true.material.") + names[i], format_exact(constants[i]));
  std::vector<double> stress;
  double largest = 0.0;
  for (double l : stretches) {
    stress.push_back(homogeneous_stress(material, test, l).nominal_stress);
    largest = std::max(largest, std::abs(stress.back()));
  }
  SplitMix64 noise_draws(seed);
  for (std::size_t i = 0; i < stretches.size(); ++i) {
    MaterialTestPoint p;
    p.stretch = stretches[i];
    p.sigma = relative_noise * std::max(std::abs(stress[i]), 0.05 * largest);
    p.nominal_stress = stress[i] + p.sigma * noise_draws.standard_normal();
    p.line = static_cast<int>(i + 1);
    data.points.push_back(p);
  }
  return data;
}

void material_test_residuals(const MaterialTestData& data, double weight, const MaterialSpec& material,
                             Eigen::VectorXd& residual, Eigen::MatrixXd* d_residual) {
  const Eigen::Index n = static_cast<Eigen::Index>(data.points.size());
  const double root_weight = std::sqrt(weight);
  residual.resize(n);
  if (d_residual) d_residual->resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const MaterialTestPoint& p = data.points[i];
    HomogeneousStress model;
    try {
      model = homogeneous_stress(material, data.test, p.stretch);
    } catch (const SolverError& error) {
      throw SolverError(where(data.source, static_cast<unsigned>(p.line)) + error.what());
    }
    residual(i) = root_weight * (model.nominal_stress - p.nominal_stress) / p.sigma;
    if (d_residual)
      for (int c = 0; c < 3; ++c) (*d_residual)(i, c) = root_weight * model.d_stress_d_constants[c] / p.sigma;
  }
}

}  // namespace ancfit
