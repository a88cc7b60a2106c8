# The two commands: `make demo` (the paper's two-sphere experiment) and `make test` (every test).
# Both install what is missing (Debian packages, .venv), build incrementally, and are quick
# when nothing changed.
PY      := .venv/bin/python
BUILD   := build
JOBS    ?= $(shell nproc 2>/dev/null || echo 2)
SITE     = $(shell $(PY) -c "import sysconfig; print(sysconfig.get_paths()['purelib'])")

.PHONY: all setup build demo test test-cpp test-python benchmark sanitize fuzz fuzz-corpus ci clean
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

# The test suites under ASan+UBSan (gcc; CTest and pytest) and ThreadSanitizer (clang, libomp,
# Archer; CTest), in build-asan/ and build-tsan/ (tools/sanitize.sh, docs/robustness.md).
sanitize: build
	@tools/setup.sh --sanitize
	JOBS=$(JOBS) tools/sanitize.sh

# Each fuzz harness (tests/fuzz) for FUZZ_SECONDS (default 60) under libFuzzer, clang, ASan+UBSan
# (build-fuzz/), then the Python readers; new findings go to tests/fuzz/regressions/.
fuzz: build
	@tools/setup.sh --fuzz
	JOBS=$(JOBS) tools/fuzz.sh

# Rewrites the seed corpus tests/fuzz/corpus/ (the template seeds need the built package).
fuzz-corpus: build
	$(PY) tools/make_fuzz_corpus.py

# What CI runs (.ci/run): every test, then every test again under the sanitizers.
ci: test sanitize

clean:
	rm -rf $(BUILD) build-asan build-tsan build-fuzz bindings/python/clumpdem/_*.so bindings/python/clumpdem/libclumpdem_core.so
