# hmpc: the two entry points are `make demo` (the main job) and `make test`.
# Both do their own set-up (Debian packages, .venv, CMake configure).
BUILD     ?= build
BUILD_TYPE ?= Release
JOBS      ?= $(shell nproc)
PREFIX    := $(CURDIR)/.venv/lib/python3.11/site-packages/cmeel.prefix
CMAKE_ARGS ?=
# ccache (scripts/setup.sh installs it): the wheel's build (make python)
# compiles the library's units with the flags of build/, and takes them
# from the cache.
LAUNCHER   = $(if $(shell command -v ccache),-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

.PHONY: all setup configure build test demo benchmark results-doc servo-table noise-table deadline-table bench san-configure sanitize fuzz format clean python tune

all: build

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt: | setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DCMAKE_PREFIX_PATH=$(PREFIX) \
	  -DHMPC_BUILD_PYTHON=ON -DPython_EXECUTABLE=$(CURDIR)/.venv/bin/python $(LAUNCHER) $(CMAKE_ARGS)

configure: setup $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# The main job, in under 5 minutes on two cores: the robot table, URDFs and
# skeleton pictures into results/robots; the paper's evaluation (section
# IV-A), robots A-E x {hmpc, mpc, hqp} on the spiral, every controller with
# its shipped tuned settings (settings/tuned/), into results/compare (table,
# summary.json, figures, report.md, report.html, a 3-D replay per robot:
# docs/viewer.md); the machine's description (results/machine.json); and
# the quick benchmark (hmpc benchmark --quick: a few arms and tasks of both
# splits at their edge speeds, docs/benchmark.md) into
# results/benchmark_quick. What make demo ran before and no longer does: the
# compares on the MuJoCo plant and with --preset paper (results/compare_mujoco,
# compare_paper, compare_paper_mujoco) and the eight real arms' compares
# (scripts/real_arms.sh, results/real_arms): the benchmark runs the real
# arms, on the MuJoCo plant with the module servo (make benchmark); the
# others remain one command each (hmpc compare --plant mujoco, --preset
# paper; bash scripts/real_arms.sh).
demo: build
	$(BUILD)/apps/hmpc robots --out results/robots
	MPLBACKEND=Agg .venv/bin/python python/skeleton.py results/robots
	.venv/bin/python python/machine_info.py results/machine.json
	$(BUILD)/apps/hmpc compare --out results/compare
	$(BUILD)/apps/hmpc benchmark --quick --out results/benchmark_quick

# The benchmark (docs/benchmark.md): every controller at each arm's edge
# speed and one ladder step slower, on the training split (A-E, 10 random
# arms of seed 1; spiral, square) and the held-out split (the eight real
# arms, 10 random arms of seed 101; tilted_circle, zigzag, step,
# reach_out), 5 seeds per case, on the MuJoCo plant with the module servo,
# into results/benchmark (summary.json, report.md, the Pareto figures).
benchmark: build
	$(BUILD)/apps/hmpc benchmark --out results/benchmark

# docs/results.md and the measured part of docs/benchmark.md, generated from
# the committed result files of make demo and make benchmark
# (python/results_doc.py); tests/benchmark/test_results_doc.py checks that
# they are what the files give.
results-doc:
	.venv/bin/python python/results_doc.py

# The measured table of docs/plant.md: A-E and the Panda, every controller,
# on the MuJoCo plant with each servo, default settings (untuned), into
# results/servo/SERVO/summary.json; make results-doc puts it in the doc.
SERVO_ROBOTS := $(foreach r,A B C D E panda,robots/$(r).yaml)
servo-table: build
	@set -e; for s in ideal module; do \
	  $(BUILD)/apps/hmpc compare --robots $(SERVO_ROBOTS) --plant mujoco --servo $$s --tuned none \
	    --no-report --out results/servo/$$s; \
	done

# The velocity_source table of docs/plant.md: hmpc, mpc and hqp on the spiral
# with `velocity_source: measured` and `command`, default settings otherwise,
# under the benchmark's conditions (module servo, noise, model error) and
# with the ideal servo and more noise, on the training arms A and D (seeds
# 1-3) and the held-out UR5 and Panda (seeds 4-6), into
# results/noise/summary.json (python/noise_table.py, two compares at a
# time); make results-doc puts it in the doc.
noise-table: build
	.venv/bin/python python/noise_table.py --hmpc $(BUILD)/apps/hmpc

# The deadline figures of docs/performance.md ("The deadline, measured"):
# hmpc bench on D with the planner in the step and sliced, 100 random arms
# of seed 21 with it sliced, and settings/1khz.yaml on the MuJoCo plant on D
# and the Panda, one command at a time, into results/deadline/summary.json
# (python/deadline_table.py: the commands, machine, load, commit and date;
# the runs' logs not kept). Wall clock: run it on a quiet machine. make
# results-doc puts it in the doc, with issue #32's targets checked.
deadline-table: build
	.venv/bin/python python/deadline_table.py --hmpc $(BUILD)/apps/hmpc

# The shipped tuned settings (settings/tuned/, docs/tuning.md): every
# controller through the same procedure on the benchmark's training split
# (results/benchmark/summary.json: every training case at its edge speed and
# one step slower, MuJoCo, module servo, the benchmark's noise and model
# error at seeds 1 and 2), started from results/tune/CONTROLLER/start.yaml
# (the shipped files before this tuning), the held-out split scored beside
# it; results in results/tune/CONTROLLER/. Copy results/tune/*/settings.yaml
# to settings/tuned/CONTROLLER.yaml to ship a new tuning, then re-run make
# benchmark.
TUNE_CONDITIONS := --plant mujoco --servo module --noise-q 1e-5 --noise-v 1e-4 --model-error 0.1 \
                   --run-seeds 1 2
tune: build setup
	.venv/bin/python python/tune_cases.py results/benchmark/summary.json results/tune/cases.yaml
	@set -e; for c in hqp mpc hmpc; do \
	  $(BUILD)/apps/hmpc tune --controller $$c --cases results/tune/cases.yaml $(TUNE_CONDITIONS) \
	    --settings results/tune/$$c/start.yaml --budget 64 --seed 1 --out results/tune/$$c; \
	done

# `import hmpc` in .venv: the package built by scikit-build-core (pyproject.toml)
# and installed into .venv, as `pip install .` does, without build isolation
# (the venv has the pinned build requirements), in its own build directory.
python: setup
	.venv/bin/python -m pip install --no-build-isolation -Cbuild-dir=$(BUILD)/wheel \
	  $(if $(shell command -v ccache),-Ccmake.define.CMAKE_CXX_COMPILER_LAUNCHER=ccache) .

bench: build
	$(BUILD)/bench/hmpc_bench --benchmark_min_time=0.2

# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer, and
# the libFuzzer targets, from one instrumented build (clang-14, $(ASAN_BUILD)):
# RelWithDebInfo, optimised enough for the closed-loop tests, with lines in
# the reports. Left out there: the `matrix` tests (not compiled: hundreds of
# closed loops, measurements rather than code paths), the `install` label (an
# outside project cannot link the instrumented library without ASan's
# runtime first) and python_report; the largest closed-loop matrices run on
# a subset of arms (tests/CMakeLists.txt).
ASAN_BUILD ?= build-asan
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# EIGEN_MALLOC_ALREADY_ALIGNED=1 (a public definition of the hmpc target,
# CMakeLists.txt): under ASan (__SANITIZE_ADDRESS__) Eigen would switch to
# its own aligned malloc/free, while the uninstrumented libpinocchio
# allocates with plain malloc; a pinocchio::Model freed in our code was then
# a heap-buffer-overflow in handmade_aligned_free (found by
# test_fuzz_regressions under ASan).
# Debug information as line tables only (-g1): the reports keep their file
# and line, and the Pinocchio-heavy units compile faster than with -g.
SAN_FLAGS := -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
FUZZ_TARGETS := fuzz_task fuzz_robot fuzz_settings fuzz_step fuzz_cases
san-configure: setup
	CC=clang-14 CXX=clang++-14 cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_PREFIX_PATH=$(PREFIX) $(SAN_FLAGS) -DHMPC_SANITIZE=ON -DHMPC_FUZZ=ON -DHMPC_BUILD_BENCH=OFF \
	  $(CMAKE_ARGS)

sanitize: san-configure
	cmake --build $(ASAN_BUILD) -j$(JOBS)
	$(SAN_ENV) ctest --test-dir $(ASAN_BUILD) --output-on-failure -j$(JOBS) -LE 'matrix|install'

# The fuzz targets of the task, robot, settings and case-file loaders and the
# control step (in $(ASAN_BUILD),
# beside the sanitized suite), each run for FUZZ_TIME seconds from the seed
# corpus in fuzz/corpus/ (new inputs go to $(ASAN_BUILD)/corpus/). Crashes
# land in $(ASAN_BUILD)/crashes/: fix them, then keep the input under
# tests/fuzz_regressions/.
FUZZ_TIME  ?= 60
fuzz: san-configure
	cmake --build $(ASAN_BUILD) -j$(JOBS) --target $(FUZZ_TARGETS)
	@set -e; for t in $(FUZZ_TARGETS); do \
	  c=$${t#fuzz_}; mkdir -p $(ASAN_BUILD)/corpus/$$c $(ASAN_BUILD)/crashes/$$c; \
	  echo "== $$t: $(FUZZ_TIME) s"; \
	  (cd $(ASAN_BUILD) && UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ./fuzz/$$t \
	    -max_total_time=$(FUZZ_TIME) -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
	    -artifact_prefix=crashes/$$c/ -dict=$(CURDIR)/fuzz/yaml.dict \
	    corpus/$$c $(CURDIR)/fuzz/corpus/$$c $(CURDIR)/tests/fuzz_regressions/$$c); \
	done

format:
	find include src apps tests bench examples -name '*.hpp' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
