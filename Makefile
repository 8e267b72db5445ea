# ancfit — top-level entry points.  `make test` and `make demo` install the
# Debian 12 packages they need (as root, non-interactive), configure a Release
# build in build/, build, and run.  Nothing is downloaded at build time.

DEBIAN_PACKAGES := cmake g++ make libeigen3-dev libceres-dev libnlopt-cxx-dev \
  libboost-program-options-dev catch2 libfccp-dev libtomlplusplus-dev \
  nlohmann-json3-dev liblapack-dev libspectra-dev python3-matplotlib libopenmpi-dev openmpi-bin \
  clang libclang-rt-14-dev clang-format ninja-build
JOBS ?= 2
BUILD := build
BUILD_SAN := build-sanitize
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

# Unity builds (8 sources per compiler run): each source's share of the
# common headers is parsed once per batch.  Ninja, because it compiles the
# layers' batches side by side where make waits for each library before the
# next.  The clean Release build takes 260 s against 484 s (docs/performance.md,
# "The test suite").  A source with its own compile options is built alone
# (CMake's rule).  For quick edit-compile cycles configure a build of your own
# without it.
FAST_CONFIGURE := -G Ninja -DCMAKE_UNITY_BUILD=ON
$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(FAST_CONFIGURE)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The checked build, with clang: ASan + UBSan, and the libFuzzer targets of
# the readers from the same objects.  Line tables only, not full debug
# information: the sanitizers' reports keep file and line, and the build
# takes about half the time (docs/performance.md, "The CI's steps").
SAN_FLAGS := -O2 -gline-tables-only -DNDEBUG
$(BUILD_SAN)/CMakeCache.txt: | deps
	CXX=clang++ CC=clang cmake -S . -B $(BUILD_SAN) -DCMAKE_BUILD_TYPE=RelWithDebInfo $(FAST_CONFIGURE) \
	  -DANCFIT_FUZZ=ON "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=$(SAN_FLAGS)"

build-sanitize: deps $(BUILD_SAN)/CMakeCache.txt
	@grep -q '^CMAKE_CXX_COMPILER:.*clang' $(BUILD_SAN)/CMakeCache.txt || \
	  { echo "error: $(BUILD_SAN)/ was configured with another compiler than clang (an older checkout): remove it, or run make clean" >&2; exit 1; }
	cmake --build $(BUILD_SAN) -j $(JOBS)

test-release: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The same suite again under AddressSanitizer + UndefinedBehaviorSanitizer,
# less the tests tagged [unsanitized] (CMakeLists.txt says which and why), to
# keep the pass under 10 minutes.
test-sanitize: build-sanitize
	cd $(BUILD_SAN) && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS)

test: test-release test-sanitize

# libFuzzer targets of the nine readers (tests/fuzz/: case, fit file, fit
# problem, tank run, force table, material test, journal, posterior samples,
# raw tracks), from the checked build; each runs FUZZ_SECONDS
# (tools/run_fuzzers.sh).  `make test-sanitize` replays their checked-in corpus.
build-fuzz: build-sanitize

fuzz: build-sanitize
	./tools/run_fuzzers.sh $(BUILD_SAN) $(FUZZ_SECONDS)

# The short run CI does after the tests: 9 targets x 10 s, about the 80 s
# the four targets took at 20 s each.
fuzz-smoke: FUZZ_SECONDS = 10
fuzz-smoke: fuzz

demo: build
	./tools/demo.sh $(BUILD)/ancfit

bench: build
	$(BUILD)/bench_static

clean:
	rm -rf $(BUILD) $(BUILD_SAN)
