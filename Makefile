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
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: deps build test lint demo bench format clean

# The C++ sources CI checks and `make format` rewrites.
CXX_SOURCES = find src tests bench python -name '*.h' -o -name '*.cc'

deps:
	@missing=$$(for p in $(DEBIAN_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "installing:" $$missing; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	fi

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

format:
	$(CXX_SOURCES) | xargs clang-format -i

clean:
	rm -rf $(BUILD) demo/out
