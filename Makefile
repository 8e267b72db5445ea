# ancfit — top-level entry points.  `make test` and `make demo` install the
# Debian 12 packages they need (as root, non-interactive), configure a Release
# build in build/, build, and run.  Nothing is downloaded at build time.

DEBIAN_PACKAGES := cmake g++ make libeigen3-dev libceres-dev libnlopt-cxx-dev \
  libboost-program-options-dev catch2 libfccp-dev libtomlplusplus-dev \
  nlohmann-json3-dev liblapack-dev libspectra-dev python3-matplotlib libopenmpi-dev openmpi-bin \
  clang libclang-rt-14-dev
JOBS ?= 2
BUILD := build
BUILD_SAN := build-sanitize
BUILD_FUZZ := build-fuzz
FUZZ_SECONDS ?= 120

.PHONY: all deps build build-sanitize build-fuzz test test-release test-sanitize fuzz fuzz-smoke demo bench clean

all: build

# Install only what is missing, so a provisioned machine does not touch apt.
deps:
	@missing=""; for p in $(DEBIAN_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  if [ "$$(id -u)" -ne 0 ]; then echo "error: need root to install:$$missing" >&2; exit 1; fi; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing; \
	fi

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

build-sanitize: deps
	cmake -S . -B $(BUILD_SAN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANCFIT_SANITIZE=ON
	cmake --build $(BUILD_SAN) -j $(JOBS)

test-release: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The same suite again under AddressSanitizer + UndefinedBehaviorSanitizer,
# less the longest transient runs (several minutes together there; the
# transient solver is sanitized through the other transient tests, and these
# run in the Release pass) and the two posterior runs on the pipe (the
# sampler is sanitized through its unit tests and the resume test), to keep
# the pass under 10 minutes.  The stability
# check end to end is two such transients (2500 steps) through the binary.
SANITIZE_SKIP := stability changes at each fold of the damping path|the slowest roots by shift-invert Arnoldi|a damping path that stops short|steady solver agrees with the transient run|transient run settles on the steady relative equilibrium|generalized-alpha conserves energy|free vibration decays at|simulate --check-stability: whirl|the stability check reaches its perturbed state on the 1423 m pipe|ancfit posterior on a pipe twin|ancfit posterior: a normal prior pulls|design --posterior reads the chains
# And the statistical twin tests over 20 to 40 noise replicates (each
# replicate a fit or more; minutes under the sanitizers): the code they run
# is sanitized through the one-replicate tests of the same commands.
SANITIZE_SKIP := $(SANITIZE_SKIP)|over 20 replicates|weaker on the misspecified twin|over 40 replicates|in at least 19 of 20 replicates|compare --variant prefers|compare --variant does not reject|validate: the variant with|validate with a discrepancy|the truth covered at the nominal rate
test-sanitize: build-sanitize
	cd $(BUILD_SAN) && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) -E '$(SANITIZE_SKIP)'

test: test-release test-sanitize

# libFuzzer targets of the four readers (case, fit, tank run, force table),
# built with clang and ASan/UBSan; each runs FUZZ_SECONDS (tools/run_fuzzers.sh).
build-fuzz: deps
	CXX=clang++ CC=clang cmake -S . -B $(BUILD_FUZZ) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DANCFIT_FUZZ=ON
	cmake --build $(BUILD_FUZZ) -j $(JOBS) --target fuzz_targets

fuzz: build-fuzz
	./tools/run_fuzzers.sh $(BUILD_FUZZ) $(FUZZ_SECONDS)

# The short run CI does after the tests.
fuzz-smoke: FUZZ_SECONDS = 20
fuzz-smoke: fuzz

demo: build
	./tools/demo.sh $(BUILD)/ancfit

bench: build
	$(BUILD)/bench_static

clean:
	rm -rf $(BUILD) $(BUILD_SAN) $(BUILD_FUZZ)
