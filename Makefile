# The two commands of the README: `make demo` (set up, run every scenario, write metrics and
# pictures into runs/) and `make test` (set up, build and run the C++ and Python test suites).
PYTHON ?= python3
JOBS ?= 2
OUT ?= runs

.PHONY: demo test install system-deps test-deps cpp-tests py-tests typecheck sanitize bench clean

system-deps:
	bash scripts/install-system-deps.sh

install: system-deps
	$(PYTHON) -m pip install --quiet .

demo: install
	$(PYTHON) -m swarmnav demo --out $(OUT)

test-deps: system-deps
	$(PYTHON) -m pip install --quiet ".[test,sweep,dask]"
	@for f in .ci/*-deps.sh; do [ -f "$$f" ] || continue; PYTHON=$(PYTHON) bash "$$f" || exit 1; done

cpp-tests: system-deps
	cmake -S . -B build/tests -G Ninja -DSWARMNAV_BUILD_BENCH=ON
	cmake --build build/tests -j $(JOBS)
	ctest --test-dir build/tests --output-on-failure -j $(JOBS)

py-tests: test-deps
	$(PYTHON) -m pytest

typecheck: test-deps
	$(PYTHON) -m mypy

test: cpp-tests py-tests typecheck

sanitize: system-deps
	cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSWARMNAV_SANITIZE=ON -DSWARMNAV_BUILD_BENCH=OFF
	cmake --build build/sanitize -j $(JOBS)
	ctest --test-dir build/sanitize --output-on-failure -j $(JOBS)

bench: system-deps
	cmake -S . -B build/bench -G Ninja
	cmake --build build/bench -j $(JOBS) --target swarm_bench
	./build/bench/cpp/swarm_bench --robots 10000 --steps 50

clean:
	rm -rf build runs
