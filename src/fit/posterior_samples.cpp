// Reading posterior samples for the Bayesian design (posterior_samples.hpp).
#include "ancfit/fit/posterior_samples.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/text_file.hpp"

namespace ancfit {
namespace {

struct ChainRow {
  long iteration, walker;
  int line;
  std::vector<double> values;
};

std::string joined(const std::vector<std::string>& cells) {
  std::string text;
  for (std::size_t i = 0; i < cells.size(); ++i) text += (i ? "," : "") + cells[i];
  return text;
}

long whole_number(const std::filesystem::path& path, unsigned line, const std::string& cell, const char* column) {
  double value = 0.0;
  if (read_cell_number(cell, value) != CellNumber::Finite || value < 0.0 || value != std::floor(value) || value > 1e15)
    throw InputError(where(path, line) + "column " + column + ": expected an integer >= 0, got " + shown_cell(cell));
  return static_cast<long>(value);
}

// DIR/posterior.json's burn_in, when the file is there and has one.
// What posterior.json says of its chain, when the file is there: the
// burn-in, whether the sampler trusted the chain, and the fit file it sampled.
struct ChainRecord {
  std::optional<long> burn_in;
  std::optional<bool> trusted;
  std::string fit_file;
};

ChainRecord read_chain_record(const std::filesystem::path& file) {
  ChainRecord record;
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) return record;
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(read_text_file(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": not valid JSON (" + e.what() + ")");
  }
  if (!json.is_object()) return record;
  if (json.contains("burn_in")) {
    const nlohmann::json& b = json["burn_in"];
    if (!b.is_number_integer() || b.get<long>() < 0)
      throw InputError(file.string() + ": burn_in: expected an integer >= 0 (iterations dropped), got " + b.dump());
    record.burn_in = b.get<long>();
  }
  if (json.contains("trusted") && json["trusted"].is_boolean()) record.trusted = json["trusted"].get<bool>();
  if (json.contains("fit_file") && json["fit_file"].is_string()) record.fit_file = json["fit_file"].get<std::string>();
  return record;
}

}  // namespace

// Long by design: one reader of chains.csv and posterior.json, each check with
// its own message naming the file and line.
PosteriorSamples read_posterior_samples(const std::filesystem::path& directory, const std::vector<std::string>& labels,
                                        const std::vector<bool>& positive, int count) {
  if (count < 1) throw InputError("--posterior-samples: expected an integer >= 1, got " + std::to_string(count));
  PosteriorSamples out;
  out.chains = directory / "chains.csv";
  const std::filesystem::path& path = out.chains;
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw InputError(path.string() + ": cannot open (expected the chains of `ancfit posterior` in " +
                     directory.string() + ")");
  const std::string text = read_text_file(path);

  std::vector<std::string> expected = {"iteration", "walker", "log_posterior"};
  expected.insert(expected.end(), labels.begin(), labels.end());
  std::vector<ChainRow> rows;
  std::set<std::pair<long, long>> keys;
  bool header_seen = false;
  std::istringstream lines(text);
  std::string line_text;
  unsigned line = 0;
  while (std::getline(lines, line_text)) {
    ++line;
    const std::string_view trimmed = trim_cell(line_text);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    const std::vector<std::string> cells = split_cells(line_text);
    if (!header_seen) {
      header_seen = true;
      if (cells != expected)
        throw InputError(where(path, line) + "header: expected '" + joined(expected) +
                         "' (the fit's parameters, in its order), got '" + joined(cells) + "'");
      continue;
    }
    if (cells.size() != expected.size())
      throw InputError(where(path, line) + "expected " + std::to_string(expected.size()) + " cells, got " +
                       std::to_string(cells.size()));
    ChainRow row;
    row.line = static_cast<int>(line);
    row.iteration = whole_number(path, line, cells[0], "iteration");
    row.walker = whole_number(path, line, cells[1], "walker");
    double log_posterior = 0.0;
    const CellNumber lp = read_cell_number(cells[2], log_posterior);
    if (lp != CellNumber::Finite && !(lp == CellNumber::NotFinite && trim_cell(cells[2]) == "-inf"))
      throw InputError(where(path, line) + "column log_posterior: expected a number, got " + shown_cell(cells[2]));
    for (std::size_t j = 0; j < labels.size(); ++j) {
      double v = 0.0;
      if (read_cell_number(cells[3 + j], v) != CellNumber::Finite)
        throw InputError(where(path, line) + "column " + labels[j] + ": expected a finite number, got " +
                         shown_cell(cells[3 + j]));
      if (j < positive.size() && positive[j] && !(v > 0.0))
        throw InputError(where(path, line) + "column " + labels[j] +
                         ": expected a positive value (the fit takes its log), got " + shown_cell(cells[3 + j]));
      row.values.push_back(v);
    }
    if (!keys.insert({row.iteration, row.walker}).second)
      throw InputError(where(path, line) + "iteration " + std::to_string(row.iteration) + ", walker " +
                       std::to_string(row.walker) + " given twice");
    // Outside the prior's support: not a sample of the posterior.
    if (lp != CellNumber::Finite) {
      ++out.outside_support;
      continue;
    }
    rows.push_back(std::move(row));
  }
  if (!header_seen) throw InputError(path.string() + ": no header (expected '" + joined(expected) + "')");
  if (rows.empty()) throw InputError(path.string() + ": no samples after the header");

  std::set<long> iterations;
  for (const ChainRow& r : rows) iterations.insert(r.iteration);
  out.iterations = static_cast<int>(iterations.size());
  const std::filesystem::path json = directory / "posterior.json";
  long first_kept = 0;
  const ChainRecord record = read_chain_record(json);
  out.trusted = record.trusted;
  out.fit_file = record.fit_file;
  if (const auto& given = record.burn_in) {
    // An iteration number: ancfit posterior's chains.csv starts there.
    if (*given > *iterations.rbegin())
      throw InputError(json.string() + ": burn_in: expected at most the last iteration of " + path.string() + " (" +
                       std::to_string(*iterations.rbegin()) + "), got " + std::to_string(*given));
    out.burn_in = static_cast<int>(*given);
    out.burn_in_source = json.string();
    out.chain_length = *iterations.rbegin() + 1;
    first_kept = *given;
  } else {
    out.burn_in = out.iterations / 2;
    out.burn_in_source = "half the iterations";
    out.chain_length = out.iterations;
    first_kept = *std::next(iterations.begin(), out.burn_in);
  }
  std::vector<const ChainRow*> kept;
  for (const ChainRow& r : rows)
    if (r.iteration >= first_kept) kept.push_back(&r);
  std::sort(kept.begin(), kept.end(), [](const ChainRow* a, const ChainRow* b) {
    return a->iteration != b->iteration ? a->iteration < b->iteration : a->walker < b->walker;
  });
  out.rows_after_burn_in = static_cast<long>(kept.size());
  const long m = out.rows_after_burn_in, n = std::min<long>(count, m);
  for (long i = 0; i < n; ++i) {
    const ChainRow* r = kept[static_cast<std::size_t>(i * m / n)];
    out.values.push_back(r->values);
    out.lines.push_back(r->line);
  }
  return out;
}

}  // namespace ancfit
