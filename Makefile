# Entry points of the README. Each installs what is missing, configures and builds first.
#   make demo  - run both paper studies; data, figures and the 3D replay page (view.html) in
#                runs/paper-altitude and runs/paper-force
#   make test  - run every test: the four below, one after the other (what CI runs)
#     make test-unit     - the GoogleTest suites of the release build (the quick loop)
#     make test-sanitize - every test built with clang, AddressSanitizer and UndefinedBehaviorSanitizer
#     make test-fuzz     - each libFuzzer harness of fuzz/ for FUZZ_SECONDS (45) on its committed corpus
#     make test-slurm    - docs/sweeps.md's SLURM job array on a one-node SLURM started here (root)
#   make reproduce - regenerate docs/reproduction/ (tables and figures of docs/reproduction.md)
JOBS ?= $(shell nproc)
SLURM_STAGES ?= recipe,preempt
QUADFORCE := build/release/src/quadforce/cli/quadforce
# One target at a time, even under -j: each one installs packages and builds with all the cores.
.NOTPARALLEL:

.PHONY: deps configure build cli demo test test-unit test-sanitize test-fuzz test-slurm reproduce clean

deps:
	scripts/install-deps.sh

configure: deps
	cmake --preset release

build: configure
	cmake --build --preset release -j $(JOBS)

# Only the quadforce binary: what the demo runs (no tests, no benchmarks).
cli: configure
	cmake --build --preset release -j $(JOBS) --target quadforce

demo: cli
	$(QUADFORCE) run paper-altitude --out runs/paper-altitude
	$(QUADFORCE) run paper-force --out runs/paper-force
	$(QUADFORCE) plot runs/paper-altitude
	$(QUADFORCE) plot runs/paper-force
	$(QUADFORCE) view runs/paper-altitude
	$(QUADFORCE) view runs/paper-force

# Every test: what CI runs. test-unit alone is the quick loop.
test: test-unit test-sanitize test-fuzz test-slurm

test-unit: build
	ctest --preset release -j $(JOBS)

test-sanitize: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

# The fuzzers share the asan build (its code is compiled with -fsanitize=fuzzer-no-link too), so
# that CI compiles the project with clang once.
test-fuzz: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS) --target quadforce_fuzzers
	scripts/run-fuzzers.sh build/asan

# Installs slurm-wlm and munge (scripts/install-deps.sh slurm) and starts SLURM's daemons on
# localhost, as root. SLURM_STAGES=recipe runs the job array and its merge without the
# preempted tasks.
test-slurm: cli
	tests/slurm/run-slurm-test.sh --stages $(SLURM_STAGES) $(QUADFORCE)

reproduce: cli
	/usr/bin/python3 scripts/reproduce.py --quadforce $(QUADFORCE)

clean:
	rm -rf build runs
