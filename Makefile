# Entry points of the README. Each installs what is missing, configures and builds first.
#   make demo  - run both paper studies; data and figures in runs/paper-altitude and runs/paper-force
#   make test  - run every test
#   make test-sanitize - every test built with clang, AddressSanitizer and UndefinedBehaviorSanitizer
#   make test-fuzz - each libFuzzer harness of fuzz/ for FUZZ_SECONDS (45) on its committed corpus
#   make reproduce - regenerate docs/reproduction/ (tables and figures of docs/reproduction.md)
JOBS ?= $(shell nproc)
QUADFORCE := build/release/src/quadforce/cli/quadforce

.PHONY: deps build demo test test-sanitize test-fuzz reproduce clean

deps:
	scripts/install-deps.sh

build: deps
	cmake --preset release
	cmake --build --preset release -j $(JOBS)

demo: build
	$(QUADFORCE) run paper-altitude --out runs/paper-altitude
	$(QUADFORCE) run paper-force --out runs/paper-force
	$(QUADFORCE) plot runs/paper-altitude
	$(QUADFORCE) plot runs/paper-force

test: build
	ctest --preset release -j $(JOBS)

test-sanitize: deps
	cmake --preset asan
	cmake --build --preset asan -j $(JOBS)
	ctest --preset asan -j $(JOBS)

test-fuzz: deps
	cmake --preset fuzz
	cmake --build --preset fuzz -j $(JOBS)
	scripts/run-fuzzers.sh build/fuzz

reproduce: build
	/usr/bin/python3 scripts/reproduce.py --quadforce $(QUADFORCE)

clean:
	rm -rf build runs
