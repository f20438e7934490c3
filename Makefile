# Two commands on a fresh Debian 12 machine: `make demo` and `make test`.
# Both bootstrap the Debian packages that are missing, configure, build with every core and run.

JOBS ?= $(shell nproc)
# Warnings are errors in CI (CI=true); developers with newer compilers are not broken by default.
WERROR ?= $(if $(CI),ON,OFF)
CMAKE_FLAGS ?=
CITYLOD := build/release/tools/citylod
DEMO_OUT ?= out/demo
# Unity build (see CMakeLists.txt): on in CI, where every build starts from nothing; off by default
# so that an edit recompiles one file. `make test UNITY=ON` builds what CI builds.
UNITY ?= $(if $(CI),ON,OFF)
# Debug information: full for development; line tables only in CI (backtraces and sanitizer
# reports keep file:line), which takes a third off the compile time of the template-heavy files.
DEBUG_INFO ?= $(if $(CI),-g1,-g)
# Seconds each libFuzzer target runs in `make fuzz`.
FUZZ_SECONDS ?= 60

.PHONY: all bootstrap configure build demo test sanitizer-build test-asan fuzz format format-check bench bench-peers clean

all: build

bootstrap:
	@scripts/bootstrap.sh

configure: bootstrap
	cmake --preset release -DCITYLOD_WERROR=$(WERROR) -DCITYLOD_UNITY=$(UNITY) \
	    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 $(DEBUG_INFO) -DNDEBUG" $(CMAKE_FLAGS)

build: configure
	cmake --build --preset release -j $(JOBS)

demo: build
	@scripts/demo.sh $(CITYLOD) $(DEMO_OUT)

test: build
	ctest --preset release -j $(JOBS)

# One clang tree for both sanitizer jobs: the unit tests and the libFuzzer targets under ASan+UBSan
# (libFuzzer ships in libclang-rt, which Debian's clang only recommends). See docs/reliability.md.
SANITIZER_PACKAGES := clang libclang-rt-14-dev

sanitizer-build:
	@EXTRA_PACKAGES="$(SANITIZER_PACKAGES)" scripts/bootstrap.sh
	cmake --preset asan -DCITYLOD_WERROR=$(WERROR) -DCITYLOD_UNITY=$(UNITY) \
	    -DCMAKE_CXX_FLAGS_DEBUG="$(DEBUG_INFO) -O1" $(CMAKE_FLAGS)
	cmake --build --preset asan -j $(JOBS)

test-asan: sanitizer-build
	ctest --preset asan -j $(JOBS)

# Each libFuzzer target for FUZZ_SECONDS, then the regression fixtures replayed.
fuzz: sanitizer-build
	scripts/fuzz.sh build/asan $(FUZZ_SECONDS)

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
