# Thin wrapper around CMake.  `make demo` and `make test` are the README's
# Quick start; both install missing Debian packages first.
BUILD ?= build
ASAN_BUILD ?= build-asan
JOBS ?= $(shell nproc)

.PHONY: all setup build demo test test-asan bench convergence accuracy drum-bench soak fuzz fuzz-long valgrind sweep-bench validate clean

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
	OMP_NUM_THREADS=1 $(BUILD)/bench/gs_bench

convergence: build
	$(BUILD)/bench/gs_convergence

# accuracy map at the automatic resolution: error, error bar and cost for
# Lambda Pe = 0.1 ... 1000, eps = 0.05, 0.1, 0.25 (docs/method.md s.11)
ACC_ROTATIONS ?= 2
ACC_FILL ?= 0.5
ACC_PE ?= 10
accuracy: build
	OMP_NUM_THREADS=1 $(BUILD)/bench/gs_accuracy $(ACC_ROTATIONS) $(ACC_FILL) $(ACC_PE)

# the non-circular drum (issue 16): the square at the default resolution
# and three finer ones, Id, CPU s and peak memory (docs/method.md s.14;
# about 4 minutes, most of it the finest row)
DRUM_RES ?= 100:32:16 100:64:16 200:64:16 200:128:32
drum-bench: build
	OMP_NUM_THREADS=1 $(BUILD)/bench/gs_drum $(DRUM_RES)
	@for f in 0.3 0.5 0.7; do for s in square polygon:3 polygon:6 ellipse:1.5 ellipse:2; do \
	  OMP_NUM_THREADS=1 $(BUILD)/bench/gs_drum --shape $$s --fill $$f --rotations 1 | sed -n '1p;3p'; done; done

soak: build
	$(BUILD)/bench/gs_soak

# libFuzzer on the command-line parsers and the HDF5 loaders for FUZZ_SECONDS (clang)
FUZZ_SECONDS ?= 60
fuzz: setup
	bash tests/fuzz/run.sh $(FUZZ_SECONDS)

# each target to FUZZ_RUNS executions (at most FUZZ_MAX_SECONDS each; not in
# CI): counts and coverage in build-fuzz/long.log (docs/robustness.md)
FUZZ_RUNS ?= 1000000
fuzz-long: setup
	bash tests/fuzz/run.sh --long $(FUZZ_RUNS)

# the fast unit tests and a short CLI run under valgrind memcheck
VG = valgrind -q --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite,indirect \
     --suppressions=tests/valgrind.supp
valgrind: build
	@command -v valgrind >/dev/null || (echo "valgrind missing"; exit 1)
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/tests/test_column >/dev/null
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/tests/test_flow >/dev/null
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/tests/test_physics >/dev/null
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/tests/test_advection >/dev/null
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/granseg run --rotations 0.25 --raster 20 --quiet --out $(BUILD)/vg-run
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/granseg run --eps-low 0.05 --forcing-frequency 2 --rotations 0.25 --raster 20 --no-figures --quiet --out $(BUILD)/vg-mod
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/granseg steady --lambda 10 --pe 10 --cells 10 --columns 16 --steps-per-rotation 50 --raster 20 --no-figures --quiet --out $(BUILD)/vg-steady
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/granseg params --ds 1mm --dl 3mm --omega 0.4 --radius 140mm --delta0 21.98mm >/dev/null
	OMP_NUM_THREADS=1 $(VG) $(BUILD)/granseg run --shape square --rotations 0.05 --grid 16 --columns 8 --levels 4 --checkpoint-every 0.02 --snapshots 0.03 --quiet --out $(BUILD)/vg-drum
	@echo "valgrind: no errors, no leaks"

sweep-bench: build
	@cmake --build $(BUILD) --target sweep_check >/dev/null
	bash bench/sweep_bench.sh $(BUILD)

# DEM validation (docs/validation.md): a LIGGGHTS run of a scaled drum
# (R0 = 20 mm, 1 and 2 mm grains, omega = 2 rad/s, 3 rotations; about 30 min
# on one core of the 2-core machine under load), then calibrate and compare.
# VALIDATE_NP > 1 runs LIGGGHTS under mpirun.  Not part of the test run.
VALIDATE_DIR ?= results/dem-r20
VALIDATE_NP ?= 1
VALIDATE_CASE ?= --radius 20mm --ds 1mm --dl 2mm --omega 2 --rotations 3 --settle 0.6 \
                 --dump-every 0.02 --steps-per-contact 50
validate: build
	$(BUILD)/granseg dem init $(VALIDATE_DIR) $(VALIDATE_CASE)
	@if [ $(VALIDATE_NP) -gt 1 ]; then l="mpirun --allow-run-as-root -np $(VALIDATE_NP) liggghts"; \
	  else l=liggghts; fi; s=$$(date +%s); \
	  $$l -in $(VALIDATE_DIR)/in.drum -log $(VALIDATE_DIR)/log.liggghts > $(VALIDATE_DIR)/liggghts.out 2>&1 || exit 1; \
	  echo "validate: LIGGGHTS took $$(( $$(date +%s) - s )) s wall" | tee $(VALIDATE_DIR)/wall.txt
	$(BUILD)/granseg dem calibrate $(VALIDATE_DIR)
	$(BUILD)/granseg dem compare $(VALIDATE_DIR)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) build-fuzz
