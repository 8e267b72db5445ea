// Internals shared by the Morris and Sobol estimators and the study's
// statistics (defined in sample_runner.cpp); private to src/sensitivity/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ancfit/sensitivity/sample_runner.hpp"

namespace ancfit {
namespace gsa_detail {

// Throws ancfit::InputError unless every range is finite with lower < upper.
void check_ranges(const std::vector<ParameterRange>& ranges, const char* method);
// The checks both analyses make before reading the outputs of a design:
// the ranges, the bootstrap count and the shapes (rows a positive multiple of
// k + `extra`).  Returns rows / (k + extra): trajectories or base rows.
int check_analysis_input(const std::vector<ParameterRange>& ranges, int bootstrap, const Eigen::MatrixXd& design,
                         const std::vector<std::vector<double>>& outputs, const std::string& method, int extra);
// Uniform integer in [0, n) from one 32-bit draw, the same on every platform.
std::size_t uniform_index(std::uint64_t draw, std::size_t n);  // draw < 2^32 (mt19937)
// Phi^-1((1 + confidence) / 2); throws InputError unless 0 < confidence < 1.
double two_sided_z(double confidence);
// Number of outputs (size of the first non-empty result; 0 if none) and, per
// run, whether it is usable (non-empty, that size, all finite).
int usable_runs(const std::vector<std::vector<double>>& outputs, std::vector<char>& usable);
// Sample standard deviation (n - 1) of values.
double sample_std(const std::vector<double>& values);

}  // namespace gsa_detail

}  // namespace ancfit
