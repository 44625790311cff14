# Thin wrapper around CMake.  `make demo` and `make test` are the README's
# Quick start; both install missing Debian packages first.
BUILD ?= build
ASAN_BUILD ?= build-asan
JOBS ?= $(shell nproc)

.PHONY: all setup build demo test test-asan bench convergence sweep-bench clean

all: build

setup:
	@bash scripts/setup.sh

build: setup
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/granseg run --out results/default

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-asan: setup
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGS_SANITIZE=ON >/dev/null
	@cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ctest --output-on-failure -j $(JOBS)

bench: build
	$(BUILD)/bench/gs_bench

convergence: build
	$(BUILD)/bench/gs_convergence

sweep-bench: build
	@cmake --build $(BUILD) --target sweep_check >/dev/null
	bash bench/sweep_bench.sh $(BUILD)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
