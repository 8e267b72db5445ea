// Averaging raw marker tracks into a tank run, with standard errors that
// account for the correlation in time.
//
// The pipe keeps oscillating (VIV), so successive samples of a marker are
// strongly correlated and the naive standard error sqrt(var / N) is far too
// small.  For a stationary series the variance of the mean of N samples is
//
//   Var(mean) = (C(0) / N) * sum_{k=-(N-1)}^{N-1} (1 - |k|/N) rho(k)
//             ~ C(0) * 2 tau_int / N,    tau_int = 1/2 + sum_{k>=1} rho(k),
//
// with C(k) the autocovariance at lag k (in samples) and rho(k) = C(k)/C(0).
// tau_int is estimated as Sokal proposed (A. D. Sokal, "Monte Carlo methods
// in statistical mechanics", 1996; also Madras & Sokal 1988, and emcee's
// autocorr.integrated_time): the estimated rho(k) are summed for k = 1..W
// and W is the smallest lag with W >= c * tau_int(W), c = 5.  Summing all
// lags would add up noise (the variance of the full sum does not go to zero);
// a fixed small window would cut off the tail; the self-consistent window
// keeps the bias ~ exp(-c) and the statistical error ~ sqrt(2 (2W+1) / N).
//
//   C(k)  = (1/N) sum_{i=0}^{N-1-k} (x_i - mean)(x_{i+k} - mean)   (biased, as usual)
//   sigma = sqrt(var * 2 tau_int / N),   var = C(0) N / (N - 1),
//
// i.e. the naive standard error with the effective sample size N / (2 tau_int).
// Choices: tau_int is not allowed below 1/2 (an anticorrelated estimate does
// not make the mean better known than from independent samples); when no W
// up to N/2 satisfies the condition the series is too short for its
// correlation time and the result says so (window_found = false).  The
// samples are taken as equally spaced in time (the lag is a sample count);
// tau_int is reported in samples.  C(k) is summed directly for k <= 100 and
// taken from an FFT (zero-padded, Eigen's kissfft) beyond, so a long series
// that decorrelates slowly costs O(N log N).
#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <complex>
#include <cmath>
#include <limits>
#include <numeric>
#include <span>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "ancfit/data/tank_data.hpp"
#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/text_file.hpp"
#include "general/csv_reader.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

constexpr const char* kTrackColumns = "columns t, marker, x, y, z and optionally s";

struct Sample {
  double t, x, y, z, s;
  unsigned line;
};

struct Track {
  std::string id;
  std::vector<Sample> samples;  // all of the file's, then sorted by t
};

std::string quoted_id(const std::string& id) { return "'" + id + "'"; }

// The mean, summed as deviations from the first value (so that a constant
// series averages to itself exactly) in long double.
double precise_mean(std::span<const double> x) {
  const double reference = x.front();
  long double sum = 0.0L;
  for (double value : x) sum += static_cast<long double>(value - reference);
  return reference + static_cast<double>(sum / static_cast<long double>(x.size()));
}

// C(k) = (1/N) sum_i d_i d_{i+k} for all k < N, as the inverse transform of
// |FFT(d)|^2 with d zero-padded to at least 2N (no wrap-around).
std::vector<double> autocovariance_by_fft(const std::vector<double>& d) {
  const std::size_t n = d.size();
  std::size_t padded_size = 1;
  while (padded_size < 2 * n) padded_size <<= 1;
  std::vector<double> padded(padded_size, 0.0);
  std::copy(d.begin(), d.end(), padded.begin());
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, padded);
  for (auto& value : spectrum) value = std::norm(value);
  std::vector<double> correlation;
  fft.inv(correlation, spectrum);  // scaled by 1 / padded_size
  correlation.resize(n);
  for (double& value : correlation) value /= static_cast<double>(n);
  return correlation;
}

}  // namespace

SeriesMean mean_with_error(std::span<const double> x, double window_factor) {
  const std::size_t n = x.size();
  if (n < 2) throw std::invalid_argument("mean_with_error: needs at least 2 samples");
  SeriesMean result;
  result.samples = n;
  result.mean = precise_mean(x);

  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = x[i] - result.mean;
  // Directly (exact sums) for the first lags, where the window is found for
  // any series that decorrelates within ~20 samples; beyond, all lags at once
  // by FFT, so that a slowly decorrelating long series costs O(N log N), not O(N^2).
  constexpr std::size_t kDirectLags = 100;
  std::vector<double> by_fft;
  const auto autocovariance = [&](std::size_t lag) {
    if (lag <= kDirectLags) {
      long double c = 0.0L;
      for (std::size_t i = 0; i + lag < n; ++i) c += static_cast<long double>(d[i]) * d[i + lag];
      return static_cast<double>(c / static_cast<long double>(n));
    }
    if (by_fft.empty()) by_fft = autocovariance_by_fft(d);
    return by_fft[lag];
  };
  const double c0 = autocovariance(0);
  result.variance = c0 * static_cast<double>(n) / static_cast<double>(n - 1);
  result.naive_sigma = std::sqrt(result.variance / static_cast<double>(n));
  if (!(c0 > 0.0)) {  // constant series: nothing to correlate
    result.tau_int = 0.5;
    result.window = 0;
    result.sigma = 0.0;
    return result;
  }

  double tau = 0.5;
  const std::size_t max_window = n / 2;
  std::size_t window = 0;
  bool found = false;
  for (std::size_t lag = 1; lag <= max_window; ++lag) {
    tau += autocovariance(lag) / c0;
    window = lag;
    if (static_cast<double>(lag) >= window_factor * tau) {
      found = true;
      break;
    }
  }
  result.window = static_cast<int>(window);
  result.window_found = found;
  result.tau_int = std::max(tau, 0.5);
  result.sigma = std::sqrt(result.variance * 2.0 * result.tau_int / static_cast<double>(n));
  return result;
}

namespace {

struct TrackFile {
  std::vector<Track> tracks;  // in order of first appearance
  bool has_s = false;
};

// Every row of the file, read and checked, in the window or not: nothing is
// skipped unseen.  Grouped by marker.
TrackFile read_tracks(const fs::path& tracks, const std::string& text) {
  QuotedCsvReader<6> reader(tracks.string(), text.data(), text.data() + text.size());
  try {
    reader.read_header(io::ignore_missing_column, "t", "marker", "x", "y", "z", "s");
  } catch (...) {
    rethrow_csv_error(tracks, reader.get_file_line(), kTrackColumns);
  }
  const unsigned header_line = reader.get_file_line();
  for (const char* required : {"t", "marker", "x", "y", "z"})
    if (!reader.has_column(required))
      throw InputError(where(tracks, header_line) + "missing column '" + required + "' (expected " + kTrackColumns +
                       ")");
  TrackFile file;
  file.has_s = reader.has_column("s");
  std::unordered_map<std::string, std::size_t> index_of;
  std::size_t rows = 0;
  for (;;) {
    char *t = nullptr, *id = nullptr, *x = nullptr, *y = nullptr, *z = nullptr, *s = nullptr;
    bool got = false;
    try {
      got = reader.read_row(t, id, x, y, z, s);
    } catch (...) {
      rethrow_csv_error(tracks, reader.get_file_line(), kTrackColumns);
    }
    if (!got) break;
    const unsigned line = reader.get_file_line();
    Sample sample{};
    sample.line = line;
    sample.t = parse_number(t, tracks, line, "t");
    sample.x = parse_number(x, tracks, line, "x");
    sample.y = parse_number(y, tracks, line, "y");
    sample.z = parse_number(z, tracks, line, "z");
    sample.s = file.has_s ? parse_number(s, tracks, line, "s") : 0.0;
    const std::string marker = id ? id : "";
    if (marker.empty())
      throw InputError(where(tracks, line) + "column marker: expected a marker id, got an empty cell");
    const auto [entry, inserted] = index_of.emplace(marker, file.tracks.size());
    if (inserted) file.tracks.push_back(Track{marker, {}});
    file.tracks[entry->second].samples.push_back(sample);
    ++rows;
  }
  if (rows == 0)
    throw InputError(where(tracks, header_line) +
                     "no data rows after the header (expected samples t, marker, x, y, z)");
  return file;
}

// The window [t_start, t_end] (t_end <= t_start: to the end of the file).
struct Window {
  double start, end;
  bool to_end;
  bool contains(double t) const { return t >= start && (to_end || t <= end); }
  std::string text() const {
    std::string text = "[";
    text.append(std::isfinite(start) ? format_number(start) : std::string("start"));
    text.append(", ").append(to_end ? std::string("end") : format_number(end));
    return text.append("] s");
  }
};

// What the averaging of all tracks says in the run's metadata.
struct AverageNotes {
  double used_first = std::numeric_limits<double>::infinity();
  double used_last = -std::numeric_limits<double>::infinity();
  std::size_t fewest = std::numeric_limits<std::size_t>::max(), most = 0;
  double tau_max = 0.0;
  std::string tau_max_where, floored, unconverged;
};

// One marker: the means over the window, sigma the standard errors of the
// means of x and y.  `track` is sorted by t.
TankMarker average_track(Track& track, const fs::path& tracks, const Window& window, bool has_s, AverageNotes& notes) {
  std::stable_sort(track.samples.begin(), track.samples.end(),
                   [](const Sample& a, const Sample& b) { return a.t < b.t; });
  for (std::size_t i = 1; i < track.samples.size(); ++i)
    if (track.samples[i].t == track.samples[i - 1].t) {
      // stable_sort keeps equal times in file order: [i - 1] is the earlier line.
      const Sample& earlier = track.samples[i - 1];
      const Sample& later = track.samples[i];
      throw InputError(where(tracks, later.line) + "column t: marker " + quoted_id(track.id) +
                       " has a second sample at t = " + format_number(later.t) + " s (first on line " +
                       std::to_string(earlier.line) + ")");
    }

  std::vector<double> xs, ys, zs, ss;
  for (const Sample& sample : track.samples) {
    if (!window.contains(sample.t)) continue;
    xs.push_back(sample.x);
    ys.push_back(sample.y);
    zs.push_back(sample.z);
    ss.push_back(sample.s);
    notes.used_first = std::min(notes.used_first, sample.t);
    notes.used_last = std::max(notes.used_last, sample.t);
  }
  const std::size_t n = xs.size();
  if (n < kMinSamplesPerMarker)
    throw InputError(where(tracks, 0) + "marker " + quoted_id(track.id) + ": only " + std::to_string(n) +
                     " samples with t in " + window.text() + " (expected at least " +
                     std::to_string(kMinSamplesPerMarker) + "; the file has " + std::to_string(track.samples.size()) +
                     " for it, t = " + format_number(track.samples.front().t) + ".." +
                     format_number(track.samples.back().t) + " s)");
  notes.fewest = std::min(notes.fewest, n);
  notes.most = std::max(notes.most, n);

  TankMarker marker;
  marker.id = track.id;
  marker.z = precise_mean(zs);
  if (has_s) marker.s = precise_mean(ss);
  for (const auto& [series, coordinate] : {std::pair{&xs, 'x'}, std::pair{&ys, 'y'}}) {
    const SeriesMean stats = mean_with_error(*series, 5.0);
    double sigma = stats.sigma;
    const std::string name = track.id + " " + coordinate;
    if (!(sigma >= kSigmaFloor)) {
      sigma = kSigmaFloor;
      notes.floored += (notes.floored.empty() ? "" : ", ") + name;
    }
    if (!stats.window_found)
      notes.unconverged += (notes.unconverged.empty() ? "" : ", ") + name +
                           " (tau_int >= " + format_significant(stats.tau_int, 4) + " of " + std::to_string(n) +
                           " samples)";
    if (stats.tau_int > notes.tau_max) {
      notes.tau_max = stats.tau_int;
      notes.tau_max_where = name;
    }
    (coordinate == 'x' ? marker.x : marker.y) = stats.mean;
    (coordinate == 'x' ? marker.sigma_x : marker.sigma_y) = sigma;
  }
  return marker;
}

}  // namespace

TankRun average_tracks(const fs::path& tracks, double t_start, double t_end) {
  if (std::isnan(t_start) || std::isnan(t_end))
    throw std::invalid_argument("average_tracks: the window bounds are NaN");
  const Window window{t_start, t_end, !(t_end > t_start)};

  const std::string text = read_text_file(tracks);
  TankRun run;
  run.source = tracks;
  run.metadata = parse_metadata(text, tracks);
  TrackFile file = read_tracks(tracks, text);

  AverageNotes notes;
  for (Track& track : file.tracks) run.markers.push_back(average_track(track, tracks, window, file.has_s, notes));
  std::stable_sort(run.markers.begin(), run.markers.end(),
                   [](const TankMarker& a, const TankMarker& b) { return a.z < b.z; });

  const double shown_start = std::isfinite(t_start) ? t_start : notes.used_first;
  const double shown_end = window.to_end ? notes.used_last : t_end;
  run.set("averaged_from", tracks.string());
  run.set("window", format_number(shown_start) + ".." + format_number(shown_end));
  run.set("samples", std::to_string(notes.fewest));
  if (notes.most != notes.fewest) run.set("samples_max", std::to_string(notes.most));
  run.set("tau_int_max", format_significant(notes.tau_max, 4));
  run.set("tau_int_max_at", notes.tau_max_where);
  run.set("sigma_method",
          "standard error of the mean with the integrated autocorrelation time "
          "(Sokal window c = 5; tau_int in samples)");
  if (!notes.floored.empty())
    run.set("note_sigma_floor", "zero scatter, sigma set to " + format_number(kSigmaFloor) + " m for " + notes.floored);
  if (!notes.unconverged.empty())
    run.set("note_tau_window", "autocorrelation window not reached within half the samples for " + notes.unconverged +
                                   "; sigma may be too small, average over a longer window");
  return run;
}

}  // namespace ancfit
