// Tank data: marker profiles measured in the towing tank, and the raw marker
// tracks they are averaged from (calibration.md §1).
//
// A tank run is a CSV file:
//
//   # rpm = 250                  metadata, "# key = value", anywhere ('#' in
//   # current_speed = 0.3        the first column); other '#' lines are comments
//   z,x,y,sigma_x,sigma_y,marker header: z, x, y required (m); s, sigma_x,
//   0.1,0.0012,-0.0003,2e-4,2e-4,M1   sigma_y, marker optional; nothing else
//
// z is the depth below the waterline (m, > 0 for a marker in the water), x, y
// the horizontal displacement, s the arc length from the top of the pipe,
// sigma_x, sigma_y the standard uncertainty of x and y (both or neither),
// marker an id (integer or text, unique).  Blank lines are skipped.  Anything
// else wrong is an InputError naming the file, the line and the column.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/case/markers.hpp"  // kMarkerSpacing

namespace ancfit {

struct TankMarker {
  double z = 0.0, x = 0.0, y = 0.0;           // m
  std::optional<double> s, sigma_x, sigma_y;  // m
  std::string id;                             // empty when the file has no marker column
  int line = 0;                               // line in the source file (0: not read from one)
};

struct TankRun {
  std::filesystem::path source;                               // the file read (for messages)
  std::vector<std::pair<std::string, std::string>> metadata;  // in file order, keys unique
  std::vector<TankMarker> markers;                            // in file order

  // True when every marker has sigma_x and sigma_y (the reader allows all or none).
  bool has_sigma() const;
  // The metadata value of `key` as a number; nullopt when the key is absent,
  // InputError naming the file and key when it is there but not a finite number.
  std::optional<double> number(const std::string& key) const;
  // The metadata value of `key` as written (surrounding double quotes removed).
  std::optional<std::string> text(const std::string& key) const;
  // Sets `key` to `value`, in place when present, else appended.
  void set(const std::string& key, const std::string& value);
};

// Reads and validates a tank run; InputError on anything wrong (missing file,
// missing/duplicate/unknown column, non-number, NaN/inf, sigma <= 0, sigma_x
// without sigma_y or vice versa, duplicate marker id, no data rows).
TankRun read_tank_run(const std::filesystem::path& path);

// Writes metadata lines ("# key = value"), the header and one %.17g row per
// marker, atomically.  Columns s, sigma_x/sigma_y and marker are written when
// the markers have them (all or none: std::invalid_argument otherwise, and for
// non-finite values or metadata that cannot be written on one line).
void write_tank_run(const TankRun& run, const std::filesystem::path& path);

// Checks a run against the pipe it is to be compared with: every marker below
// the waterline (z > 0) and above the bottom (z <= pipe_length - length_in_air,
// to 1e-9 m), s (when given) within [0, pipe_length], and at least as many
// points (2 per marker: x and y) as free parameters.  InputError otherwise.
void check_tank_run_geometry(const TankRun& run, double length_in_air, double pipe_length, int free_parameters);

// Checks a run's metadata against the case it is fitted with: `rpm` against
// drive.rpm, `current_speed` against environment.current_speed,
// `length_in_air` against environment.length_in_air (each to 0.1 %, the
// digits a person writes) and `name` against the case's name, each where the
// run has it and the key is not in `free_keys` (a fitted key has no value to
// compare).  InputError naming both files and both values otherwise: a run
// that belongs to another case (two files swapped) fits to nonsense.
void check_tank_run_metadata(const TankRun& run, const Case& c, const std::filesystem::path& case_file,
                             const std::vector<std::string>& free_keys = {});

// ------------------------------------------------------- averaging tracks --

// The mean of a time series and its standard error, accounting for the
// correlation between successive samples (see mean_with_error).
struct SeriesMean {
  double mean = 0.0;
  double variance = 0.0;     // sample variance (N - 1)
  double tau_int = 0.5;      // integrated autocorrelation time, in samples (>= 1/2)
  int window = 0;            // the summation window W (lags)
  bool window_found = true;  // false: W >= c tau_int(W) not reached before W = N/2
  double sigma = 0.0;        // sqrt(variance * 2 tau_int / N)
  double naive_sigma = 0.0;  // sqrt(variance / N), as if the samples were independent
  std::size_t samples = 0;
};

// Mean and standard error of the mean of equally spaced samples, by Sokal's
// automatic windowing of the integrated autocorrelation time (c = 5 by default).
// Needs at least 2 samples (std::invalid_argument otherwise).
SeriesMean mean_with_error(std::span<const double> samples, double window_factor = 5.0);

// Averages raw marker tracks (CSV with columns t, marker, x, y, z and
// optionally s; '#' metadata copied through) over t in [t_start, t_end]
// (t_end <= t_start: to the end of the file) into a tank run sorted by depth z,
// with sigma_x, sigma_y the standard errors of the means (mean_with_error).
// At least 10 samples per marker in the window, else an InputError naming the
// marker.  Adds metadata averaged_from, window, samples, tau_int_max and notes.
TankRun average_tracks(const std::filesystem::path& tracks, double t_start, double t_end);

// The floor on sigma for a marker whose scatter is zero (or below it), in m.
inline constexpr double kSigmaFloor = 1e-6;
// The fewest samples per marker average_tracks accepts.
inline constexpr std::size_t kMinSamplesPerMarker = 10;

}  // namespace ancfit
