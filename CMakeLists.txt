cmake_minimum_required(VERSION 3.25)
project(ancfit VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Floating-point expressions as written, by both compilers: clang contracts
# a * b + c into a fused multiply-add by default (-ffp-contract=on; it folds
# such constants at compile time even where the machine has no FMA), and a
# result then differs in the last bit from gcc's (0.7 + 0.1 * 12 gives
# 1.8999999999999999 against 1.9000000000000001), which breaks the bitwise
# reproducibility the shipped files and resumes rely on.
add_compile_options(-ffp-contract=off)

# The checked build (`make test-sanitize`): AddressSanitizer and
# UndefinedBehaviorSanitizer; with clang also the libFuzzer targets of
# tests/fuzz (`make fuzz`), from the same objects.  Only the readers the
# fuzzers aim at carry libFuzzer's coverage instrumentation (fuzzer-no-link:
# the layers general, case and data, and the readers' sources in problem,
# sensitivity and fit); the numerical layers would run the tests several
# times slower with it and give the fuzzers nothing to steer by.
option(ANCFIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (with clang: and the fuzz targets)" OFF)
option(ANCFIT_FUZZ "The same as ANCFIT_SANITIZE, and clang is required (the fuzz targets need libFuzzer)" OFF)
if(ANCFIT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ANCFIT_FUZZ needs clang++ (libFuzzer): configure with CXX=clang++")
  endif()
  set(ANCFIT_SANITIZE ON)
endif()
if(ANCFIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(ANCFIT_FUZZ ON)
  endif()
endif()
# Benchmarks (tools/bench) are for timing: not built into the checked build.
if(ANCFIT_SANITIZE)
  set(ANCFIT_BENCHMARKS_DEFAULT OFF)
else()
  set(ANCFIT_BENCHMARKS_DEFAULT ON)
endif()
option(ANCFIT_BENCHMARKS "Build the benchmarks of tools/bench" ${ANCFIT_BENCHMARKS_DEFAULT})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Catch2 2.13 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(LAPACK REQUIRED)
find_package(spectra 1.0 REQUIRED)  # libspectra-dev: Arnoldi for the stability check (header-only)
find_path(FCCP_INCLUDE_DIR libfccp/csv.h REQUIRED)

configure_file(include/ancfit/version.hpp.in ${CMAKE_BINARY_DIR}/generated/ancfit/version.hpp @ONLY)

# One static library per layer folder, each linking only the layers below
# it (the order is the README's, "Where things are"; test_layers.cpp reads
# it and fails on an include that goes up or sideways).  A source that calls
# up a layer shows as an undefined reference when a program is linked.
#  - problem/ (the calibration problem: fit specification, forward model,
#    residuals, uncertainty) needs no Ceres, NLopt or MPI at link time
#    (ceres/jet.h is header-only), so the commands that do not fit start
#    without Ceres' shared libraries (docs/performance.md, "Start-up").
#  - fit/ (the solve and the commands built on it) links Ceres and NLopt.
#  LAPACK: the banded LU of the solvers and the dense eigenvalues of the
#  stability check; Spectra (header-only) its Arnoldi.
# Precompiled headers for the checked build (clang): the standard library,
# Eigen, nlohmann/json and Catch2 parsed once per target.  Measured per
# source (docs/performance.md, "The CI's steps"): clang with the sanitizers
# 23.0 s against 26.5 s (test_uncertainty.cpp), 5.6 against 7.0 s
# (test_layers.cpp); gcc -O3 15.3 against 17.0 s and 4.4 against 5.6 s, but
# gcc then reports its false positives inside the system headers
# (-Wstringop-overflow in char_traits.h), so it is off for gcc by default.
# No source configures these headers with a macro of its own
# (tests/main.cpp's CATCH_CONFIG_MAIN is kept out).
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(ANCFIT_PCH_DEFAULT ON)
else()
  set(ANCFIT_PCH_DEFAULT OFF)
endif()
option(ANCFIT_PCH "Precompile the headers every source includes" ${ANCFIT_PCH_DEFAULT})
set(ANCFIT_PCH_HEADERS <algorithm> <cmath> <cstdio> <filesystem> <functional> <map> <memory> <optional>
  <sstream> <string> <vector> <Eigen/Core> <Eigen/Dense> <nlohmann/json.hpp>)
function(ancfit_precompile target)
  if(ANCFIT_PCH)
    target_precompile_headers(${target} PRIVATE ${ANCFIT_PCH_HEADERS} ${ARGN})
  endif()
endfunction()

function(ancfit_layer layer)
  file(GLOB_RECURSE layer_sources CONFIGURE_DEPENDS src/${layer}/*.cpp)
  add_library(ancfit_${layer} STATIC ${layer_sources})
  target_include_directories(ancfit_${layer} PUBLIC include ${CMAKE_BINARY_DIR}/generated)
  # Private headers live beside their sources (src/<layer>/*.hpp).
  target_include_directories(ancfit_${layer} PRIVATE src)
  target_compile_options(ancfit_${layer} PRIVATE -Wall -Wextra -Wpedantic)
  target_link_libraries(ancfit_${layer} PUBLIC ${ARGN})
  ancfit_precompile(ancfit_${layer})
endfunction()
ancfit_layer(general Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(ancfit_general PRIVATE ANCFIT_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools")
ancfit_layer(fem ancfit_general)
ancfit_layer(case ancfit_fem tomlplusplus::tomlplusplus)
ancfit_layer(data ancfit_case)
target_include_directories(ancfit_data PUBLIC ${FCCP_INCLUDE_DIR})
ancfit_layer(model ancfit_data)
ancfit_layer(solvers ancfit_model Spectra::Spectra ${LAPACK_LIBRARIES})
ancfit_layer(problem ancfit_solvers)
ancfit_layer(sensitivity ancfit_problem)
ancfit_layer(fit ancfit_problem Ceres::ceres NLopt::nlopt)
if(ANCFIT_FUZZ)
  foreach(reader_layer general case data)
    target_compile_options(ancfit_${reader_layer} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  # The fit file, its cross-file checks and the material tests; the journal
  # records of a fit, a posterior and a study; the posterior's samples.
  set_source_files_properties(src/problem/fit_spec.cpp src/problem/fit_schema.cpp src/problem/fit_problem.cpp
    src/problem/material_test.cpp TARGET_DIRECTORY ancfit_problem
    PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link SKIP_PRECOMPILE_HEADERS ON)
  set_source_files_properties(src/sensitivity/sample_runner.cpp TARGET_DIRECTORY ancfit_sensitivity
    PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link SKIP_PRECOMPILE_HEADERS ON)
  set_source_files_properties(src/fit/fit_solve.cpp src/fit/ensemble_sampler.cpp src/fit/posterior_samples.cpp
    TARGET_DIRECTORY ancfit_fit PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link SKIP_PRECOMPILE_HEADERS ON)
endif()

# Two programs.  `ancfit` has the commands that need neither Ceres nor MPI
# (simulate, check, average, synth, --help, --version) and links
# the layers up to problem/ only; for fit, compare, design, posterior and sensitivity it
# replaces itself (execv, the same argv and process, so mpirun and signals
# see no difference) by `ancfit-calibrate` from its own directory, which has
# every command, links ancfit_fit, ancfit_sensitivity and MPI, and is installed beside it.
set(ANCFIT_CALIBRATION_PROGRAM ancfit-calibrate)
file(GLOB ANCFIT_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
list(FILTER ANCFIT_CLI_SOURCES EXCLUDE REGEX "/src/cli/exec_calibration\\.cpp$")
add_executable(${ANCFIT_CALIBRATION_PROGRAM} ${ANCFIT_CLI_SOURCES})
target_link_libraries(${ANCFIT_CALIBRATION_PROGRAM} PRIVATE ancfit_fit ancfit_sensitivity Boost::program_options)
target_compile_definitions(${ANCFIT_CALIBRATION_PROGRAM} PRIVATE ANCFIT_ALL_COMMANDS=1)
target_compile_options(${ANCFIT_CALIBRATION_PROGRAM} PRIVATE -Wall -Wextra -Wpedantic)
ancfit_precompile(${ANCFIT_CALIBRATION_PROGRAM})

set(ANCFIT_LIGHT_CLI_SOURCES main.cpp common.cpp simulate.cpp check.cpp average.cpp synth.cpp
  exec_calibration.cpp)
list(TRANSFORM ANCFIT_LIGHT_CLI_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/src/cli/")
add_executable(ancfit ${ANCFIT_LIGHT_CLI_SOURCES})
target_link_libraries(ancfit PRIVATE ancfit_problem Boost::program_options)
target_compile_definitions(ancfit PRIVATE
  ANCFIT_CALIBRATION_PROGRAM="$<TARGET_FILE_NAME:${ANCFIT_CALIBRATION_PROGRAM}>")
target_compile_options(ancfit PRIVATE -Wall -Wextra -Wpedantic)
ancfit_precompile(ancfit)
# Built together: `ancfit fit` needs the other program.
add_dependencies(ancfit ${ANCFIT_CALIBRATION_PROGRAM})
install(TARGETS ancfit ${ANCFIT_CALIBRATION_PROGRAM} RUNTIME DESTINATION bin)

# Optional: `mpirun -np N ancfit sensitivity ...` splits the runs of a study,
# `mpirun -np N ancfit fit ...` the starts of a multistart, over processes
# (Open MPI from Debian: libopenmpi-dev openmpi-bin).  Every MPI call is the
# CLI's, in src/cli/processes.cpp; the library builds without it.
option(ANCFIT_WITH_MPI "Build the MPI drivers of ancfit sensitivity and fit when MPI is found" ON)
if(ANCFIT_WITH_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(ANCFIT_WITH_MPI AND MPI_CXX_FOUND)
  message(STATUS "ancfit: MPI found (${MPIEXEC_EXECUTABLE}): ancfit sensitivity and fit run under mpirun")
  target_link_libraries(${ANCFIT_CALIBRATION_PROGRAM} PRIVATE MPI::MPI_CXX)
  target_compile_definitions(${ANCFIT_CALIBRATION_PROGRAM} PRIVATE ANCFIT_WITH_MPI=1)
  set(ANCFIT_MPIEXEC "${MPIEXEC_EXECUTABLE}")
else()
  message(STATUS "ancfit: no MPI: ancfit sensitivity and fit run on one process (the [mpi] tests fail)")
  set(ANCFIT_MPIEXEC "")
endif()

enable_testing()
file(GLOB ANCFIT_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
add_executable(ancfit_tests ${ANCFIT_TEST_SOURCES})
ancfit_precompile(ancfit_tests <catch2/catch.hpp>)
# Catch2's main is compiled alone: in a batch or after the precompiled
# catch.hpp, CATCH_CONFIG_MAIN would come too late to define Catch itself.
set_source_files_properties(tests/main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(ancfit_tests PRIVATE ancfit_fit ancfit_sensitivity Catch2::Catch2)
# Unit tests of private parts (the path predictor) reach src/ directly.
target_include_directories(ancfit_tests PRIVATE src)
target_compile_definitions(ancfit_tests PRIVATE
  ANCFIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ANCFIT_BINARY="$<TARGET_FILE:ancfit>"
  ANCFIT_MPIEXEC="${ANCFIT_MPIEXEC}"
  ANCFIT_CALIBRATION_PROGRAM="$<TARGET_FILE_NAME:${ANCFIT_CALIBRATION_PROGRAM}>")
add_dependencies(ancfit_tests ancfit ${ANCFIT_CALIBRATION_PROGRAM})
include(Catch)
# The checked build leaves out the tests tagged [unsanitized]: the longest
# transient runs and the statistical twins over 20 to 40 replicates (minutes
# each under the sanitizers); the code they run is sanitized through the
# shorter tests of the same solvers and commands, and they run in Release.
if(ANCFIT_SANITIZE)
  # "~[.]" too: a spec of exclusions alone would select the hidden tests
  # (the generator of a shipped file among them).
  catch_discover_tests(ancfit_tests TEST_SPEC "~[unsanitized]~[.]")
else()
  catch_discover_tests(ancfit_tests)
endif()
# The style of every C++ file (.clang-format), once: in the Release pass.
if(NOT ANCFIT_SANITIZE)
  add_test(NAME "the tree follows .clang-format" COMMAND ${CMAKE_SOURCE_DIR}/tools/check_format.sh)
endif()

if(ANCFIT_BENCHMARKS)
  file(GLOB ANCFIT_BENCH_SOURCES CONFIGURE_DEPENDS tools/bench/*.cpp)
  foreach(bench_source ${ANCFIT_BENCH_SOURCES})
    get_filename_component(bench_name ${bench_source} NAME_WE)
    add_executable(${bench_name} ${bench_source})
    target_link_libraries(${bench_name} PRIVATE ancfit_fit ancfit_sensitivity)
    target_compile_definitions(${bench_name} PRIVATE ANCFIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  endforeach()
endif()

# Fuzz targets (tests/fuzz), one per reader; `make fuzz` builds and runs them.
if(ANCFIT_FUZZ)
  add_custom_target(fuzz_targets)
  file(GLOB ANCFIT_FUZZ_SOURCES CONFIGURE_DEPENDS tests/fuzz/fuzz_*.cpp)
  foreach(fuzz_source ${ANCFIT_FUZZ_SOURCES})
    get_filename_component(fuzz_name ${fuzz_source} NAME_WE)
    add_executable(${fuzz_name} ${fuzz_source})
    target_link_libraries(${fuzz_name} PRIVATE ancfit_fit ancfit_sensitivity)
    target_link_options(${fuzz_name} PRIVATE -fsanitize=fuzzer)
    target_compile_definitions(${fuzz_name} PRIVATE ANCFIT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    add_dependencies(fuzz_targets ${fuzz_name})
    # The checked-in corpus (tests/fuzz/corpus/<target>/), each input run
    # once (-runs=0: the corpus is read and executed, no fuzzing).
    add_test(NAME "${fuzz_name} replays its corpus"
      COMMAND ${fuzz_name} -runs=0 -timeout=5 ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus/${fuzz_name})
  endforeach()
endif()
