# The two commands: `make demo` and `make test`. Both install missing packages first.
PRESET ?= release
BUILD_DIR := build/$(PRESET)
FOOTFALL := $(BUILD_DIR)/bin/footfall
DEMO_OUT ?= out/demo
CTEST_JOBS ?= 2

.PHONY: all deps build demo test asan bench clean

all: build

deps:
	scripts/install-deps.sh

build: deps
	cmake --preset $(PRESET)
	cmake --build --preset $(PRESET)

# The main job on the built-in defaults; prints where its outputs are.
demo: build
	scripts/demo.sh "$(FOOTFALL)" "$(DEMO_OUT)"

test: build
	ctest --preset $(PRESET) -j $(CTEST_JOBS)

# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (browser and slow labels excluded).
asan: deps
	cmake --preset asan
	cmake --build --preset asan
	ctest --preset asan -j $(CTEST_JOBS) -LE "browser|slow"

bench: build
	@for b in $(BUILD_DIR)/bench/bench_*; do echo "== $$b"; $$b; done

clean:
	rm -rf build
