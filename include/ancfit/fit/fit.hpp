// Calibration, the whole of it: the least-squares problem over tank runs
// (fit_problem.hpp, src/problem/fit_problem.cpp) and its solution
// (fit_solve.hpp, src/fit/fit_solve.cpp).
#pragma once

#include "ancfit/problem/fit_problem.hpp"
#include "ancfit/fit/fit_solve.hpp"
