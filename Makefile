# unshake: `make demo` and `make test` are all a fresh Debian 12 machine needs.
BUILD ?= build
JOBS ?= $(shell nproc)
# Everything the build, the tests and the demo use, from Debian.
DEBIAN_PACKAGES := cmake g++ make pkg-config libopencv-dev libopencv-contrib-dev libfftw3-dev \
  libeigen3-dev libceres-dev libcli11-dev nlohmann-json3-dev libgtest-dev libbenchmark-dev \
  libpng-dev libjpeg-dev libtiff-dev libdeflate-dev libexiv2-dev libdlib-dev \
  libavformat-dev libavcodec-dev libswscale-dev libavutil-dev \
  tesseract-ocr tesseract-ocr-eng \
  pybind11-dev python3-dev python3-numpy python3-pytest clang-format
# What `make fuzz` adds: clang with its sanitizer and libFuzzer runtimes, and LLVM's OpenMP.
FUZZ_PACKAGES := clang libclang-rt-dev libomp-dev
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_JOBS ?= 1
# The stages whose unit tests `make sanitize-test` and CI run under ASan + UBSan, longest first.
SANITIZE_STAGES := restore kernel motion sensor image util
# CI's fuzz pass (fuzz/run.sh with FUZZ_RUNS): every target this many inputs from its seeds
# (-seed=1; fewer for the slowest readers, ~5 s each), at most FUZZ_CI_SECONDS each, $(JOBS) at once.
FUZZ_CI_RUNS ?= 5000 jpeg=100 gpmf_payload=1000
FUZZ_CI_SECONDS ?= 30
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: deps fuzz-deps build test lint demo bench format clean fuzz-configure fuzz sanitize-test \
  ci-sanitize

# The C++ sources CI checks and `make format` rewrites.
CXX_SOURCES = find src tests bench python fuzz -name '*.h' -o -name '*.cc'

# Installs those of the Debian packages given that are missing.
define install_missing
	@missing=$$(for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing:" $$missing; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi
endef

deps:
	$(call install_missing,$(DEBIAN_PACKAGES))

fuzz-deps: deps
	$(call install_missing,$(FUZZ_PACKAGES))

build: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# What CI checks before the tests: the format (.clang-format) and the layering (docs/architecture.md).
lint: deps
	$(CXX_SOURCES) | xargs clang-format --dry-run -Werror
	python3 tools/layer_check.py

demo: build
	./demo/run.sh $(BUILD)/src/unshake/exe/unshake

bench: build
	./bench/run_all.sh $(BUILD)

# The readers' fuzz targets and the reader stages' unit tests, under ASan + UBSan, in their own
# build folder (docs/reliability.md, "Fuzzing").
fuzz-configure: fuzz-deps
	CC=clang CXX=clang++ cmake -S . -B $(FUZZ_BUILD) -DUNSHAKE_FUZZ=ON -DUNSHAKE_FFT_WISDOM=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo

# Every fuzz target for FUZZ_SECONDS (FUZZ_JOBS at once, FUZZ_TARGETS to pick some).
fuzz: fuzz-configure
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzzers
	FUZZ_JOBS=$(FUZZ_JOBS) fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# The sanitized stages' unit tests under ASan + UBSan + LeakSanitizer (fuzz/sanitize_tests.sh).
sanitize-test: fuzz-configure
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(SANITIZE_STAGES:%=unshake_%_test)
	fuzz/sanitize_tests.sh $(FUZZ_BUILD) $(SANITIZE_STAGES)

# What CI runs after `make test` (.ci/run): sanitize-test's tests, then the deterministic fuzz
# pass (docs/reliability.md, "In CI").
ci-sanitize: fuzz-configure
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(SANITIZE_STAGES:%=unshake_%_test) fuzzers
	fuzz/sanitize_tests.sh $(FUZZ_BUILD) $(SANITIZE_STAGES)
	FUZZ_JOBS=$(JOBS) FUZZ_RUNS="$(FUZZ_CI_RUNS)" fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_CI_SECONDS)

format:
	$(CXX_SOURCES) | xargs clang-format -i

clean:
	rm -rf $(BUILD) demo/out
