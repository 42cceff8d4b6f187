# Entry points of the README. Each installs what is missing, configures and builds first.
#   make demo  - run both paper studies; data and figures in runs/paper-altitude and runs/paper-force
#   make test  - run every test
#   make reproduce - regenerate docs/reproduction/ (tables and figures of docs/reproduction.md)
#   make test-slurm - run docs/sweeps.md's SLURM job array on a one-node SLURM started here (root)
JOBS ?= $(shell nproc)
SLURM_STAGES ?= recipe,preempt
QUADFORCE := build/release/src/quadforce/cli/quadforce

.PHONY: deps configure build cli demo test test-slurm reproduce clean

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

test: build
	ctest --preset release -j $(JOBS)

# Not part of `test`: the script installs slurm-wlm and munge (scripts/install-deps.sh slurm)
# and starts SLURM's daemons, as root. SLURM_STAGES=recipe runs the job array and its merge
# without the preempted tasks (which need sweep --resume).
test-slurm: cli
	tests/slurm/run-slurm-test.sh --stages $(SLURM_STAGES) $(QUADFORCE)

reproduce: cli
	/usr/bin/python3 scripts/reproduce.py --quadforce $(QUADFORCE)

clean:
	rm -rf build runs
