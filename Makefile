# Slabcast: `make run` opens the workbench on the demo scene, `make test` runs every test.
# Both install the missing Debian packages first (.ci/debian-packages), then configure and build.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build run test build-asan test-asan build-tsan test-tsan fuzz-smoke clean

all: build

deps:
	@.ci/install-deps

$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: deps $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) --parallel $(JOBS)

run: build
	@if [ -z "$$DISPLAY$$WAYLAND_DISPLAY" ]; then \
	  echo "make run: no display to open the workbench on (DISPLAY is unset)."; \
	  echo "  Use a desktop session or 'ssh -X', or try it headless:"; \
	  echo "  xvfb-run -a $(BUILD)/app/slabcast --demo halos --screenshot halos.png"; \
	  exit 1; fi
	$(BUILD)/app/slabcast --demo halos

# One X server for the whole suite: Qt's GL classes need X here (QT_QPA_PLATFORM=xcb). -noreset: by default
# Xvfb resets itself whenever its last client disconnects, and a client that connects during the reset fails
# ("bad X server connection", seen from pvpython once in five loaded runs); with tests starting and ending on
# both cores that moment comes by chance.
XVFB = xvfb-run -a -s "-screen 0 1280x1024x24 -noreset"
test: build
	$(XVFB) env QT_QPA_PLATFORM=xcb \
	  ctest --test-dir $(BUILD) --output-on-failure --no-tests=error --parallel $(JOBS)

# Sanitizer builds (CI runs them after `make test`). Any report fails the run: UBSan and TSan halt on the
# first, ASan/LSan exit non-zero; .ci/lsan.supp lists the leaks of libraries we do not own (Mesa, fontconfig).
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
SANITIZER_ENV = ASAN_OPTIONS=detect_leaks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 LSAN_OPTIONS=suppressions=$(CURDIR)/.ci/lsan.supp \
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
SANITIZER_CMAKE = -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLABCAST_BUILD_BENCHMARKS=OFF $(CMAKE_FLAGS)
# The threaded units: the work-stealing pool and frame pipeline, the CPU compositor's tiles, the hierarchy,
# cancelling. CGAL's parallel 3D Delaunay runs on oneTBB, whose library is not instrumented (TSan reports its
# internal hand-offs as races): that one test is left out.
TSAN_TESTS = frame_pipeline_test hierarchy_test cancel_test cpu_compositor_test
TSAN_FILTER = -Hierarchy.ParallelDelaunayGivesTheSameHierarchyOnRandomPoints

# AddressSanitizer + UndefinedBehaviorSanitizer over the core and widget tests. Mesa's software driver is
# preloaded (after the ASan runtime, which must come first) so that it is never unloaded: otherwise the few
# bytes it keeps until exit are reported from a module that is gone, which no suppression can name.
ASAN_PRELOAD = $(shell gcc -print-file-name=libasan.so):$(firstword $(wildcard /usr/lib/*/dri/swrast_dri.so))
build-asan: | deps
	cmake -S . -B $(ASAN_BUILD) $(SANITIZER_CMAKE) -DSLABCAST_SANITIZE=address,undefined
	cmake --build $(ASAN_BUILD) --parallel $(JOBS)
test-asan: build-asan
	$(XVFB) env QT_QPA_PLATFORM=xcb $(SANITIZER_ENV) LD_PRELOAD=$(ASAN_PRELOAD) \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure --no-tests=error --parallel $(JOBS) -L 'core|widgets'

# ThreadSanitizer over the threaded units.
build-tsan: | deps
	cmake -S . -B $(TSAN_BUILD) $(SANITIZER_CMAKE) -DSLABCAST_SANITIZE=thread
	cmake --build $(TSAN_BUILD) --parallel $(JOBS) --target $(TSAN_TESTS)
test-tsan: build-tsan
	set -e; for t in $(TSAN_TESTS); do $(SANITIZER_ENV) $(TSAN_BUILD)/tests/$$t --gtest_brief=1 --gtest_filter='$(TSAN_FILTER)'; done

# Every libFuzzer target for FUZZ_SECONDS (CI: 30 s each), clang, ASan + UBSan; see tests/fuzz/run.
FUZZ_SECONDS ?= 30
fuzz-smoke: build | deps
	.ci/install-deps .ci/fuzz-packages
	tests/fuzz/run $(FUZZ_SECONDS)

clean:
	rm -rf $(BUILD)
