#include "sensitivity/study_csv.hpp"

#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "ancfit/general/format.hpp"
#include "sensitivity/study_indices.hpp"
#include "sensitivity/study_support.hpp"

namespace ancfit {
using namespace study_detail;

namespace {

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string samples_csv(const SensitivityStudy& study, const GlobalStudy& r) {
  std::ostringstream csv;
  csv << "row";
  for (const auto& p : study.parameter_names()) csv << "," << p;
  for (const auto& o : study.output_names()) csv << "," << o;
  csv << ",status\n";
  for (Eigen::Index row = 0; row < r.design.rows(); ++row) {
    std::vector<double> sampling(static_cast<std::size_t>(r.design.cols()));
    for (Eigen::Index c = 0; c < r.design.cols(); ++c) sampling[static_cast<std::size_t>(c)] = r.design(row, c);
    csv << row;
    for (double v : study.physical(sampling)) csv << "," << format_exact(v);
    const auto& y = r.outputs[static_cast<std::size_t>(row)];
    for (std::size_t o = 0; o < study.output_names().size(); ++o) csv << "," << (y.empty() ? "" : format_exact(y[o]));
    csv << "," << (y.empty() ? "failed" : "ok") << "\n";
  }
  return csv.str();
}

// One row per output and parameter, a column per index matrix.
std::string indices_csv(const SensitivityStudy& study, const NamedMatrices& columns) {
  std::ostringstream csv;
  csv << "output,parameter";
  for (const auto& c : columns) csv << "," << c.first;
  csv << "\n";
  const auto names = study.parameter_names();
  for (std::size_t o = 0; o < study.output_names().size(); ++o)
    for (std::size_t p = 0; p < names.size(); ++p) {
      csv << study.output_names()[o] << "," << csv_field(names[p]);
      for (const auto& c : columns) {
        const double v = (*c.second)(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(p));
        csv << "," << (std::isfinite(v) ? format_exact(v) : "");
      }
      csv << "\n";
    }
  return csv.str();
}

// Morris and Sobol: the indices (`file`) and every run of the design.
template <typename Result>
CsvTables global_tables(const SensitivityStudy& study, const Result& r, const std::string& file) {
  return {{file, indices_csv(study, index_matrices(r.indices))}, {"samples.csv", samples_csv(study, r)}};
}

}  // namespace

CsvTables study_tables(const SensitivityStudy& study, const LocalResult& r) {
  const auto names = study.parameter_names();
  std::ostringstream local;
  local << "depth,parameter,ss_x,ss_y,dx_dp,dy_dp,x,y,sigma_x,sigma_y,s\n";
  for (std::size_t p = 0; p < names.size(); ++p)
    for (Eigen::Index i = 0; i < r.ss_x.rows(); ++i) {
      const auto jp = static_cast<Eigen::Index>(p);
      local << format_exact(r.marker_z[static_cast<std::size_t>(i)]) << "," << csv_field(names[p]) << ","
            << format_exact(r.ss_x(i, jp)) << "," << format_exact(r.ss_y(i, jp)) << "," << format_exact(r.dx_dp(i, jp))
            << "," << format_exact(r.dy_dp(i, jp)) << "," << format_exact(r.model_x(i)) << ","
            << format_exact(r.model_y(i)) << "," << format_exact(r.sigma_x(i)) << "," << format_exact(r.sigma_y(i))
            << ","
            << (r.marker_s[static_cast<std::size_t>(i)] ? format_exact(*r.marker_s[static_cast<std::size_t>(i)]) : "")
            << "\n";
    }
  std::ostringstream css;
  css << "parameter,value,scale,scale_basis,css\n";
  for (std::size_t p = 0; p < names.size(); ++p)
    css << csv_field(names[p]) << "," << format_exact(r.values[p]) << "," << format_exact(r.scale[p]) << ","
        << r.scale_basis[p] << "," << format_exact(r.css(static_cast<Eigen::Index>(p))) << "\n";
  std::ostringstream outputs;
  outputs << "output,parameter,value,derivative,scaled_sensitivity\n";
  for (std::size_t o = 0; o < study.output_names().size(); ++o)
    for (std::size_t p = 0; p < names.size(); ++p) {
      const double d = r.output_derivative(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(p));
      const double s = r.scaled_sensitivity(static_cast<Eigen::Index>(o), static_cast<Eigen::Index>(p));
      outputs << study.output_names()[o] << "," << csv_field(names[p]) << "," << format_exact(r.output_values[o]) << ","
              << (std::isfinite(d) ? format_exact(d) : "") << "," << (std::isfinite(s) ? format_exact(s) : "") << "\n";
    }
  return {{"local.csv", local.str()}, {"local_css.csv", css.str()}, {"local_outputs.csv", outputs.str()}};
}

CsvTables study_tables(const SensitivityStudy& study, const OatResult& r) {
  std::map<std::string, std::string> profiles;  // per parameter (two sweeps of one parameter: one file)
  std::ostringstream outputs;
  outputs << "parameter,value";
  for (const auto& o : study.output_names()) outputs << "," << o;
  outputs << ",status\n";
  for (const SweepResult& sweep : r.sweeps) {
    std::string& csv = profiles[sweep.parameter];
    if (csv.empty()) csv = "value,s,x,y,z\n";
    for (const SweepRun& run : sweep.runs) {
      outputs << csv_field(sweep.parameter) << "," << format_exact(run.value);
      for (std::size_t o = 0; o < study.output_names().size(); ++o)
        outputs << "," << (run.ok ? format_exact(run.outputs[o]) : "");
      outputs << "," << (run.ok ? "ok" : "failed") << "\n";
      if (!run.ok) continue;
      for (std::size_t i = 0; i < run.profile.size(); ++i)
        csv += format_exact(run.value) + "," + format_exact(run.profile.s[i]) + "," + format_exact(run.profile.x[i]) +
               "," + format_exact(run.profile.y[i]) + "," + format_exact(run.profile.z[i]) + "\n";
    }
  }
  CsvTables tables;
  for (const auto& [parameter, csv] : profiles) tables["oat_" + parameter + ".csv"] = csv;
  tables["oat_outputs.csv"] = outputs.str();
  return tables;
}

CsvTables study_tables(const SensitivityStudy& study, const MorrisStudy& r) {
  return global_tables(study, r, "morris.csv");
}

CsvTables study_tables(const SensitivityStudy& study, const SobolStudy& r) {
  return global_tables(study, r, "sobol.csv");
}

}  // namespace ancfit
