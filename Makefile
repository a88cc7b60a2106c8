# The two commands: `make demo` (the paper's two-sphere experiment) and `make test` (every test).
# Both install what is missing (Debian packages, .venv), build incrementally, and are quick
# when nothing changed.
PY      := .venv/bin/python
BUILD   := build
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)
SITE     = $(shell $(PY) -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")

.PHONY: all setup build demo test test-cpp test-python benchmark clean
all: build

setup:
	@tools/setup.sh

# Configure once, then build incrementally; the package is on .venv's path via a .pth file.
build: setup
	@[ -f $(BUILD)/CMakeCache.txt ] || cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release \
	  -DPython_EXECUTABLE=$(abspath $(PY)) >/dev/null
	@cmake --build $(BUILD) -j$(JOBS)
	@test -f bindings/python/clumpdem/_core$(shell $(PY) -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")
	@echo "$(abspath bindings/python)" > "$(SITE)/clumpdem-dev.pth"

demo: build
	$(PY) scenarios/paper_two_spheres.py

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)
	$(PY) -m pytest -q tests/python

benchmark: build
	$(PY) scenarios/benchmarks/settle_spheres.py

clean:
	rm -rf $(BUILD) bindings/python/clumpdem/_*.so bindings/python/clumpdem/libclumpdem_core.so
