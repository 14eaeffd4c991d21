# hmpc: the two entry points are `make demo` (the main job) and `make test`.
# Both do their own set-up (Debian packages, .venv, CMake configure).
BUILD     ?= build
BUILD_TYPE ?= Release
JOBS      ?= $(shell nproc)
PREFIX    := $(CURDIR)/.venv/lib/python3.11/site-packages/cmeel.prefix
CMAKE_ARGS ?=

.PHONY: all setup configure build test demo bench sanitize fuzz format clean

all: build

setup:
	@bash scripts/setup.sh

$(BUILD)/CMakeCache.txt: | setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DCMAKE_PREFIX_PATH=$(PREFIX) $(CMAKE_ARGS)

configure: setup $(BUILD)/CMakeCache.txt

build: configure
	cmake --build $(BUILD) -j$(JOBS)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j$(JOBS)

# The paper's evaluation (section IV-A): robots A-E x {hmpc, mpc, hqp} on the
# spiral, into results/compare (table, summary.json, figures, report.md);
# plus the robot table, URDFs and skeleton pictures into results/robots.
demo: build
	$(BUILD)/apps/hmpc robots --out results/robots
	MPLBACKEND=Agg .venv/bin/python python/skeleton.py results/robots
	$(BUILD)/apps/hmpc compare --out results/compare

bench: build
	$(BUILD)/bench/hmpc_bench --benchmark_min_time=0.2

format:
	find include src apps tests bench examples -name '*.hpp' -o -name '*.cpp' | xargs clang-format -i

clean:
	rm -rf $(BUILD)
