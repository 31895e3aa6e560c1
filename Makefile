# The two set-up commands of the README. Each installs what is missing (Debian packages),
# configures and builds only when needed, then does its job.
PRESET ?= release
BUILD := build/$(PRESET)
JOBS ?= 2

.PHONY: deps build demo test bench fuzz fuzz-build fuzz-smoke format clean

deps:
	@bash scripts/install-deps.sh

$(BUILD)/build.ninja: CMakeLists.txt CMakePresets.json | deps
	cmake --preset $(PRESET)

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	bash scripts/demo.sh $(BUILD)/bin/umbra

test: build
	ctest --test-dir $(BUILD) -j $(JOBS) --output-on-failure --timeout 900

bench: build
	$(BUILD)/bin/umbra_bench --benchmark_min_time=0.2

# libFuzzer targets (clang, ASan + UBSan) of the readers of user files, FUZZ_RUNS inputs each.
FUZZ_RUNS ?= 100000
FUZZ_SMOKE_RUNS ?= 3000
fuzz-build:
	@bash scripts/install-deps.sh --fuzz
	cmake --preset fuzz
	cmake --build build/fuzz --target fuzz_targets -j $(JOBS)

fuzz: fuzz-build
	bash scripts/fuzz.sh build/fuzz/bin $(FUZZ_RUNS)

# The short run of CI: every target from its seeds alone with a fixed random seed, so that two
# runs of one commit try the same inputs.
fuzz-smoke: fuzz-build
	bash scripts/fuzz.sh build/fuzz/bin $(FUZZ_SMOKE_RUNS) --smoke

format:
	clang-format -i $$(git ls-files '*.h' '*.cc')

clean:
	rm -rf build
