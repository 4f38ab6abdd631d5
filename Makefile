# The two commands of the quick start, and the others. Each one installs what is missing first.
#   make demo    build, then run the main job on the built-in default
#   make test    build, then run the whole test suite (what CI runs)
#   make bench   build, then run the benchmarks (medians of 5 repetitions)

BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: all deps configure build test demo bench clean

all: build

deps:
	@scripts/install-deps

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release > $(BUILD).configure.log 2>&1 || \
	  (cat $(BUILD).configure.log; exit 1)

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	@ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

demo: build
	@scripts/demo $(BUILD)

bench: build
	@$(BUILD)/bench/ergbd_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
	  --benchmark_enable_random_interleaving=true --benchmark_min_time=0.5 $(BENCH_ARGS)

clean:
	rm -rf $(BUILD) $(BUILD).configure.log
