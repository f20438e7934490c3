# Two commands on a fresh Debian 12 machine: `make demo` and `make test`.
# Both bootstrap the Debian packages that are missing, configure, build with every core and run.

JOBS ?= $(shell nproc)
# Warnings are errors in CI (CI=true); developers with newer compilers are not broken by default.
WERROR ?= $(if $(CI),ON,OFF)
CMAKE_FLAGS ?=
CITYLOD := build/release/tools/citylod
DEMO_OUT ?= out/demo

.PHONY: all bootstrap configure build demo test test-asan format format-check bench bench-peers clean

all: build

bootstrap:
	@scripts/bootstrap.sh

configure: bootstrap
	cmake --preset release -DCITYLOD_WERROR=$(WERROR) $(CMAKE_FLAGS)

build: configure
	cmake --build --preset release -j $(JOBS)

demo: build
	@scripts/demo.sh $(CITYLOD) $(DEMO_OUT)

test: build
	ctest --preset release -j $(JOBS)

test-asan: bootstrap
	cmake --preset asan -DCITYLOD_WERROR=$(WERROR) $(CMAKE_FLAGS)
	cmake --build --preset asan -j $(JOBS) --target unit_tests
	ctest --preset asan -j $(JOBS)

format:
	@git ls-files '*.h' '*.cpp' | xargs clang-format -i

format-check: bootstrap
	@git ls-files '*.h' '*.cpp' | xargs clang-format --dry-run -Werror
	@echo "format-check: all files formatted"

bench: build
	@scripts/bench.sh build/release

# Optional: CGAL and meshoptimizer side by side with citylod; regenerates the peer tables and plots.
bench-peers:
	@scripts/bench-peers.sh

clean:
	rm -rf build out
