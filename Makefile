# Convenience wrapper around CMake/CTest. Everything real lives in CMakeLists.txt.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# Extra arguments for `cmake` configure (e.g. CMAKE_ARGS="-DNEXTING_NATIVE=ON").
CMAKE_ARGS ?=
# Arguments for the demo / benchmarks: make demo ARGS="..." ; make bench BENCH_ARGS="--benchmark_filter=..."
ARGS ?=
BENCH_ARGS ?=
CLANG_FORMAT ?= clang-format
# The compiler of the ASan build, whose sanitizer runtimes python3 preloads for the Python suite.
CXX_FOR_SANITIZE ?= g++

# Steps must run in order (bootstrap before configure, ...); parallelism happens inside cmake/ctest.
.NOTPARALLEL:
MAKEFLAGS += --no-print-directory

.PHONY: all bootstrap configure build python test demo wheel test-wheel bench bench-python soak drift sanitize sanitize-address sanitize-python sanitize-thread fuzz format clean

all: build

bootstrap:
	@NEXTING_VENV=$(VENV) bash scripts/bootstrap.sh

# The build tree also builds the Python module (build/python/site), which make test runs the Python suite
# against: it links the same main-job objects as the program, so nothing is compiled twice. `make python`
# installs the package as pip does; the wheel (make wheel) is built by pip from the sdist.
configure:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DNEXTING_PYTHON=$(PYTHON) \
	  -DNEXTING_BUILD_PYTHON=ON -DPython_EXECUTABLE=$(PYTHON) $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

# Everything Python runs in a virtual environment of the build (made by the bootstrap, with the versions
# of python/constraints.txt), not in the system's Python. The package is installed by pip
# (scikit-build-core, as `pip install .` does) into a folder of the build; pytest runs against it.
VENV ?= $(BUILD_DIR)/venv
PYTHON ?= $(abspath $(VENV))/bin/python
PY_SITE ?= $(BUILD_DIR)/python-site
python: bootstrap
	$(PYTHON) -m pip install --quiet --no-build-isolation --no-deps --upgrade --target $(PY_SITE) .

# The tests run threaded banks with more OpenMP threads than this machine has cores, and two tests at a
# time: OpenMP's default spin-waiting then burns the cores that the other threads need (a threaded
# reference test took 58 s instead of 3 s on a loaded machine). Waiting threads sleep instead; the
# benchmarks keep the default.
TEST_ENV = OMP_WAIT_POLICY=PASSIVE

# The live view's browser test (python/tests/test_live_view.py) opens the page in Debian's chromium.
# pytest runs JOBS tests at a time (pytest-xdist), and names its slowest.
PYTEST_ARGS = -q -n $(JOBS) --durations=8
test: bootstrap build
	@NEXTING_VENV=$(VENV) bash scripts/bootstrap.sh chromium
	$(TEST_ENV) ctest --test-dir $(BUILD_DIR) --output-on-failure -j$(JOBS)
	$(TEST_ENV) PYTHONPATH=$(abspath $(BUILD_DIR))/python/site NEXTING_BUILD_DIR=$(abspath $(BUILD_DIR)) \
	  $(PYTHON) -m pytest $(PYTEST_ARGS) python/tests

# A binary wheel for users without a compiler: an sdist, the wheel built from it in a folder of its own
# (python -m build with neither --sdist nor --wheel does that, which proves the sdist builds), then
# auditwheel's repair to a manylinux tag (it bundles libgomp and Debian's cpp-httplib with what that links,
# as the policy allows), in $(WHEEL_DIR). test-wheel installs it into a fresh environment with no
# compiler and runs the quickstart and python -m nexting --serve.
WHEEL_DIR ?= $(BUILD_DIR)/dist
wheel: bootstrap
	rm -rf $(WHEEL_DIR)
	$(PYTHON) -m build --no-isolation --outdir $(WHEEL_DIR)/raw .
	PATH=$(abspath $(VENV))/bin:$$PATH $(PYTHON) -m auditwheel repair --wheel-dir $(WHEEL_DIR) $(WHEEL_DIR)/raw/*.whl
	cp $(WHEEL_DIR)/raw/*.tar.gz $(WHEEL_DIR)/

test-wheel: wheel
	bash scripts/test_wheel.sh $(WHEEL_DIR)

# Builds only what the demo runs: the main job (its figures are drawn by python/nexting/plot.py, not built).
demo: bootstrap configure
	cmake --build $(BUILD_DIR) -j $(JOBS) --target critterbot_nexting
	$(BUILD_DIR)/apps/critterbot_nexting/critterbot_nexting $(ARGS)

# The benchmarks (Release build), as JSON in $(BUILD_DIR)/bench/, then the figures, ratios and plot.
BENCH_REPETITIONS ?= 5
# Every part runs whatever an earlier one reported (report.py exits non-zero on a missed target); the
# target fails at the end, naming each part that failed.
bench: bootstrap build python
	@failed=""; \
	$(BUILD_DIR)/bench/bench_memory --benchmark_out_format=json --benchmark_out=$(BUILD_DIR)/bench/bench_memory.json \
	  || failed="$$failed bench_memory"; \
	$(BUILD_DIR)/bench/bench_bank --benchmark_repetitions=$(BENCH_REPETITIONS) --benchmark_report_aggregates_only=true \
	  --benchmark_out_format=json --benchmark_out=$(BUILD_DIR)/bench/bench_bank.json $(BENCH_ARGS) \
	  || failed="$$failed bench_bank"; \
	$(PYTHON) bench/report.py $(BUILD_DIR)/bench/bench_bank.json $(BUILD_DIR)/bench/bench_memory.json \
	  --plot $(BUILD_DIR)/bench/scaling.png || failed="$$failed report.py(missed-targets)"; \
	$(BENCH_PYTHON) || failed="$$failed bench-python"; \
	if [ -n "$$failed" ]; then echo "make bench: failed or missed:$$failed" >&2; exit 1; fi

# The soak run of docs/reliability.md: SOAK_STEPS steps (about 11 minutes for 1,000,000 here).
SOAK_STEPS ?= 1000000
soak: bootstrap build
	$(BUILD_DIR)/bench/soak --steps $(SOAK_STEPS) --json $(BUILD_DIR)/bench/soak.json

# The change-following step's rounding over DRIFT_STEPS steps against a double bank, for every learner
# of the list (drift --list; DRIFT_LEARNERS="td gtd" for some); every learner runs, and the target fails
# if any one misses.
DRIFT_STEPS ?= 1000000
DRIFT_LEARNERS ?=
drift: bootstrap build
	@status=0; for learner in $(or $(DRIFT_LEARNERS),$$($(BUILD_DIR)/bench/drift --list)); do \
	  $(BUILD_DIR)/bench/drift --learner $$learner --steps $(DRIFT_STEPS) --block 20000 \
	    --csv $(BUILD_DIR)/bench/drift_$$learner.csv || status=1; \
	done; exit $$status

# What driving the bank from Python costs, against the C++ bank in the same run.
BENCH_PYTHON = PYTHONPATH=$(abspath $(PY_SITE)) $(PYTHON) bench/python_bench.py --cpp $(BUILD_DIR)/bench/bench_bank
bench-python: build python
	$(BENCH_PYTHON)

# The C++ tests (unit, examples, end to end) and the Python suite under AddressSanitizer and
# UndefinedBehaviorSanitizer (g++, in build-asan: the extension module is built there too, and python3 runs
# with the sanitizer runtimes preloaded), then the threaded tests ([threads]: the learner bank and the
# offline optimum with several OpenMP threads) under ThreadSanitizer (clang with LLVM's libomp and its
# Archer tool, in build-tsan).
SANITIZE_DIR ?= build-asan
# -O1 with line tables (ASan's own advice): the Python module's horde.cpp compiles in 76 s instead of
# 215 s at -O2 -g, and a report still names every frame's file and line.
SANITIZE_OPTIMISE ?= -O1 -g1 -DNDEBUG
TSAN_DIR ?= build-tsan
sanitize: bootstrap sanitize-address sanitize-thread

# Ninja, which compiles a target's files while the libraries it links are still building (make waits):
# the Python module's then build beside the main job's four-minute job.cpp. The 2-rank and lost-rank MPI
# tests run under the sanitizers; the 1- and 3-rank ones, the same code, only in make test.
SANITIZE_CTEST_SKIP = -LE 'install|full_optimum' -E 'sharded_horde_bit_identical_[13]_ranks'
sanitize-address: bootstrap
	cmake -G Ninja -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNEXTING_SANITIZE=address,undefined \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$(SANITIZE_OPTIMISE)" \
	  -DNEXTING_BUILD_BENCHMARKS=OFF -DNEXTING_BUILD_PYTHON=ON -DNEXTING_HEADER_CHECKS=OFF \
	  -DPython_EXECUTABLE=$(PYTHON) -DNEXTING_PYTHON=$(PYTHON) $(CMAKE_ARGS)
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	$(TEST_ENV) ctest --test-dir $(SANITIZE_DIR) --output-on-failure -j$(JOBS) $(SANITIZE_CTEST_SKIP)
	$(MAKE) sanitize-python

# Python's own allocations are not instrumented and the interpreter keeps some memory to its exit, so leak
# checking is off; every other report (use after free, overflow, undefined behaviour) fails the run.
# The files that only drive the main job as a subprocess (resume, the run's life cycle, signals, --off-policy, python -m
# nexting's evaluated run) are left out here: they spent most of the suite's time under ASan, and the
# program's checkpoint, signal, evaluation and off-policy paths run under ASan in the C++ tests above (the
# kill tests, critterbot_nexting_*).
SANITIZE_PYTEST_SKIP = --ignore=python/tests/test_main_job_resume.py --ignore=python/tests/test_run_life_cycle.py --ignore=python/tests/test_off_policy_experiment.py \
  --ignore=python/tests/test_python_main_job.py
sanitize-python:
	$(TEST_ENV) LD_PRELOAD="$$($(CXX_FOR_SANITIZE) -print-file-name=libasan.so) $$($(CXX_FOR_SANITIZE) -print-file-name=libubsan.so)" \
	  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  PYTHONPATH=$(abspath $(SANITIZE_DIR))/python/site NEXTING_BUILD_DIR=$(abspath $(SANITIZE_DIR)) \
	  $(PYTHON) -m pytest $(PYTEST_ARGS) -p no:cacheprovider python/tests $(SANITIZE_PYTEST_SKIP)

sanitize-thread:
	@NEXTING_VENV=$(VENV) bash scripts/bootstrap.sh clang libomp-14-dev
	CXX=clang++ cmake -S . -B $(TSAN_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNEXTING_SANITIZE=thread \
	  -DNEXTING_BUILD_BENCHMARKS=OFF $(CMAKE_ARGS)
	cmake --build $(TSAN_DIR) -j $(JOBS) --target nexting_thread_tests
	$(TEST_ENV) OMP_TOOL_LIBRARIES=$$(dirname $$(readlink -f $$(command -v clang++)))/../lib/libarcher.so \
	  TSAN_OPTIONS="suppressions=$(CURDIR)/tests/tsan.supp halt_on_error=1" $(TSAN_DIR)/tests/nexting_thread_tests "[threads]"

# Bounded libFuzzer runs of tests/fuzz (the .crtrlog reader, the checkpoint loader, the tile coder's input
# mapping, the Disco drop decoder), FUZZ_SECONDS each, from the committed seed corpora; new inputs go to $(FUZZ_DIR)/corpus.
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS = crtrlog checkpoint tile_coder disco
fuzz:
	@NEXTING_VENV=$(VENV) bash scripts/bootstrap.sh clang libclang-rt-14-dev
	CXX=clang++ cmake -S . -B $(FUZZ_DIR) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNEXTING_FUZZ=ON -DNEXTING_OPENMP=OFF \
	  -DNEXTING_BUILD_TESTS=OFF -DNEXTING_BUILD_EXAMPLES=OFF -DNEXTING_BUILD_APPS=OFF -DNEXTING_BUILD_BENCHMARKS=OFF -DNEXTING_INSTALL=OFF
	cmake --build $(FUZZ_DIR) -j $(JOBS)
	bash scripts/run_fuzzers.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(JOBS) $(FUZZ_TARGETS)

format:
	@dirs=""; for d in include tests examples bench; do [ -d "$$d" ] && dirs="$$dirs $$d"; done; \
	if [ -n "$$dirs" ]; then \
	  find $$dirs -type f \( -name '*.cpp' -o -name '*.hpp' \) -print0 | xargs -0 -r $(CLANG_FORMAT) -i; \
	fi

clean:
	rm -rf $(BUILD_DIR) $(SANITIZE_DIR) $(TSAN_DIR) $(FUZZ_DIR)
