// `ancfit average TRACKS.csv -o PROFILE.csv [--from T0] [--to T1] [--force]`:
// raw marker tracks (t, marker, x, y, z) -> a tank-run profile with sigma
// from the scatter, accounting for the correlation in time (see
// src/data/track_average.cpp for the method).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <string>

#include "ancfit/general/csv.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/data/tank_data.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace ancfit::cli {
namespace {

namespace po = boost::program_options;
namespace fs = std::filesystem;

double finite_time(const po::variables_map& args, const char* option) {
  const double value = args[option].as<double>();
  if (!std::isfinite(value))
    throw InputError(std::string("--") + option + ": expected a finite time in s, got " + format_number(value));
  return value;
}

}  // namespace

int run_average(int argc, char** argv) {
  return run_guarded("average", [&] {
    po::options_description visible(
        "Usage: ancfit average TRACKS.csv -o PROFILE.csv [options]\n"
        "Averages raw marker tracks (columns t, marker, x, y, z; optionally s) over a\n"
        "steady window into a tank-run profile (z, x, y, sigma_x, sigma_y, marker),\n"
        "sorted by depth.  sigma is the standard error of the mean with the integrated\n"
        "autocorrelation time (Sokal's windowing), since successive samples of an\n"
        "oscillating pipe are correlated.  '#' metadata lines are copied through.\n\nOptions");
    add_help_option(visible);
    visible.add_options()("output,o", po::value<std::string>()->value_name("PROFILE.csv"),
                          "tank-run CSV to write (required)")("from", po::value<double>()->value_name("T0"),
                                                              "start of the window in s (default: first sample)")(
        "to", po::value<double>()->value_name("T1"), "end of the window in s (default: last sample)")(
        "force,f", "overwrite PROFILE.csv if it exists")("quiet,q", "no notes on stderr");
    const auto parsed = parse_command_line(argc, argv, visible, "tracks");
    if (!parsed) return kExitOk;
    const po::variables_map& args = *parsed;
    require(args, "tracks", "average", "TRACKS.csv");
    require(args, "output", "average", "-o PROFILE.csv");
    const fs::path tracks = args["tracks"].as<std::string>();
    const fs::path output = args["output"].as<std::string>();

    const double from = args.count("from") ? finite_time(args, "from") : -std::numeric_limits<double>::infinity();
    double to = from;  // average_tracks: t_end <= t_start means to the end
    if (args.count("to")) {
      to = finite_time(args, "to");
      if (!(to > from))
        throw InputError("--to: expected a time after --from " + format_number(from) + " s, got " + format_number(to));
    }

    std::error_code error;
    if (fs::exists(output, error) && fs::equivalent(tracks, output, error))
      throw InputError(output.string() + ": is the tracks file itself (choose another output)");
    refuse_overwrite(output, args.count("force") > 0, " (use --force to overwrite it)");
    require_directory_of(output);

    const TankRun run = average_tracks(tracks, from, to);
    write_tank_run(run, output);

    if (!args.count("quiet"))
      for (const auto& [key, value] : run.metadata)
        if (key.rfind("note_", 0) == 0) print_error("note: " + value);
    const std::string samples = run.text("samples").value_or("?");
    const auto most = run.text("samples_max");
    std::printf(
        "%s: %zu marker%s averaged over t = %s s (%s%s samples each, tau_int up to %s "
        "samples) from %s\n",
        output.string().c_str(), run.markers.size(), run.markers.size() == 1 ? "" : "s",
        run.text("window").value_or("?").c_str(), samples.c_str(), most ? (".." + *most).c_str() : "",
        run.text("tau_int_max").value_or("?").c_str(), tracks.string().c_str());
    return kExitOk;
  });
}

}  // namespace ancfit::cli
