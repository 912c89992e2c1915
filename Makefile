# Slabcast: `make run` opens the workbench on the demo scene, `make test` runs every test.
# Both install the missing Debian packages first (.ci/debian-packages), then configure and build.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build run test clean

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

# One X server for the whole suite: Qt's GL classes need X here (QT_QPA_PLATFORM=xcb).
test: build
	xvfb-run -a -s "-screen 0 1280x1024x24" env QT_QPA_PLATFORM=xcb \
	  ctest --test-dir $(BUILD) --output-on-failure --no-tests=error --parallel $(JOBS)

clean:
	rm -rf $(BUILD)
