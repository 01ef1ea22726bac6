# chiaro — top-level entry points. `make demo` and `make check` each do all their own
# set-up (Debian packages, configure, build) on a fresh Debian 12 machine.
BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
CMAKE_FLAGS ?=
PREFIX     ?= /usr/local

# Every dependency is a Debian package.
PACKAGES := build-essential cmake pkg-config \
  libopenimageio-dev openimageio-tools libassimp-dev libembree-dev libfftw3-dev \
  libtomlplusplus-dev nlohmann-json3-dev libcli11-dev zlib1g-dev \
  libgtest-dev libgmock-dev libbenchmark-dev ffmpeg \
  python3-dev python3-numpy python3-pytest pybind11-dev \
  libimgui-dev libglfw3-dev xvfb xauth libgl1-mesa-dri

# The farm check (make check-farm): a one-node Slurm cluster.
FARM_PACKAGES := slurm-wlm munge

# The Blender add-on's check (make check-blender): Debian's Blender 3.4.
BLENDER_PACKAGES := blender

# Fuzzing (make fuzz): clang with libFuzzer's runtime.
FUZZ_PACKAGES := clang libclang-rt-14-dev
FUZZ_BUILD   ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_SEED    ?=
FUZZ_TARGETS := image mesh config scene pattern strokes cbrt frames colours

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: setup build install demo check check-asan check-farm setup-farm bench clean setup-fuzz fuzz-build fuzz \
  blender-addon setup-blender check-blender blender-screenshots docs-images

# Installs the Debian packages of $(1) that are missing.
define apt_install
	@missing=$$(for p in $(1); do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  echo "setup: installing $$missing"; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends $$missing; \
	else echo "setup: all Debian packages present"; fi
endef

setup:
	$(call apt_install,$(PACKAGES))

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: setup $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# Installs headers, static libraries, the image module, the CLI and the CMake package
# (find_package(chiaro)) under PREFIX. The build remembers PREFIX as the installed lib dir
# where chiaro looks for its image module (only one file is rebuilt when it changes).
install: build
	cmake -S . -B $(BUILD) -DCMAKE_INSTALL_PREFIX=$(PREFIX) > /dev/null
	cmake --build $(BUILD) -j $(JOBS)
	cmake --install $(BUILD)

demo: build
	mkdir -p out
	$(BUILD)/bin/chiaro pattern -o out/pattern.json --mask out/mask.png --log out/log.csv
	$(BUILD)/bin/chiaro soften out/pattern.json --config examples/soften.toml -o out/mask_soft.png
	$(BUILD)/bin/chiaro animate out/pattern.json --config examples/breeze.toml --frames 1-120 --overwrite \
	  -o 'out/anim/mask.####.png' --video out/breeze.mp4
	$(BUILD)/bin/chiaro lightview --size 512x512 -o out/lightview.png
	$(BUILD)/bin/chiaro render --mask out/mask_soft.png -o out/render.png --id-mask out/ids.png
	$(BUILD)/bin/chiaro render --mask out/mask_soft.png -o out/render.exr -q
	$(BUILD)/bin/chiaro shade --view default -o out/shade_default.png -q
	$(BUILD)/bin/chiaro paint --strokes examples/strokes.json -o out/painted.cbrt
	$(BUILD)/bin/chiaro shade --brightness out/painted.cbrt -o out/shade_painted.png -q
	$(BUILD)/bin/chiaro shade --view lambert -o out/shade_lambert.png -q
	$(BUILD)/bin/chiaro render -o out/exposure_sun.png -q
	$(BUILD)/bin/chiaro render --sun-direction 0.9,0.35,-0.5 -o out/exposure_evening.png -q
	$(BUILD)/bin/chiaro composite --exposure out/exposure_evening.png --exposure out/exposure_sun.png \
	  --exposure out/render.png --exposure out/exposure_sun.png --exposure out/exposure_evening.png \
	  --mask out/ids.png --mask-colors '#ff0000,#00ff00,#0000ff,#ffff00,#000000' -o out/composite.png
	@echo "demo: wrote out/pattern.json, out/mask.png, out/log.csv, out/mask_soft.png, out/anim/mask.####.png, out/breeze.mp4,"
	@echo "      out/lightview.png (+ .json), out/render.png, out/render.exr (AOV layers), out/ids.png,"
	@echo "      out/shade_default.png, out/painted.cbrt, out/shade_painted.png, out/shade_lambert.png,"
	@echo "      out/exposure_sun.png, out/exposure_evening.png and out/composite.png (ground and background from"
	@echo "      the evening light, the statue from full sun, the ball from the dappled light)"

check: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# `chiaro farm` end to end on a one-node Slurm cluster the script starts (as root) and stops
# (tests/farm/run_farm_tests.sh; under 5 minutes).
setup-farm: setup
	$(call apt_install,$(FARM_PACKAGES))

check-farm: setup-farm build
	tests/farm/run_farm_tests.sh $(BUILD)

# The Blender add-on zipped with the built Python module (and the image module beside it):
# Preferences > Add-ons > Install takes $(BUILD)/chiaro_blender.zip (docs/blender.md).
blender-addon: build
	/usr/bin/python3 blender/make_addon_zip.py $(BUILD)/python/chiaro $(BUILD)/lib/libchiaro_imageio.so \
	  $(BUILD)/chiaro_blender.zip

# The add-on in headless Blender (tests/blender/run.sh; Release build; about 1 minute).
setup-blender: setup
	$(call apt_install,$(BLENDER_PACKAGES))

check-blender: setup-blender build
	$(MAKE) blender-addon
	tests/blender/run.sh $(BUILD)

# docs/img/blender_*.png: the add-on's panels in Blender's UI under Xvfb (blender/screenshots.py)
# and Cycles renders (blender/docs_render.py), scaled down: the blender part of docs-images.
blender-screenshots: setup-blender build
	/usr/bin/python3 tools/docs_images.py $(BUILD) blender

# docs/img/*.png: every picture of README.md and docs/ (tools/docs_images.py, a few minutes):
# the demo's files, the Python tutorial's blocks, the studio tutorial's log replayed under Xvfb
# (docs/tutorial-studio.json) and headless Blender. DOCS_PARTS picks some of: demo python studio blender.
DOCS_PARTS ?=
docs-images: setup-blender build
	/usr/bin/python3 tools/docs_images.py $(BUILD) $(DOCS_PARTS)

# The same tests under AddressSanitizer + UndefinedBehaviorSanitizer (used by .ci/run), less
# the studio's and those labelled "slow" (over ~4 s under ASan: tests/slow_tests.cmake).
check-asan: setup
	cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
	  -DCHIARO_SANITIZE=ON -DCHIARO_BUILD_BENCH=OFF -DCHIARO_PYTHON=OFF -DCHIARO_STUDIO=OFF
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/.ci/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ctest --output-on-failure -j $(JOBS) -LE "studio|slow"

# libFuzzer targets for every reader (tests/fuzz/README.md), under ASan + UBSan, each run
# for FUZZ_SECONDS, JOBS targets at a time; fails on a crash, a hang (> 10 s an input), a leak or a memory blow-up.
setup-fuzz: setup
	$(call apt_install,$(FUZZ_PACKAGES))

fuzz-build: setup-fuzz
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCHIARO_FUZZ=ON -DCHIARO_SANITIZE=ON \
	  -DCHIARO_BUILD_TESTS=OFF -DCHIARO_BUILD_BENCH=OFF -DCHIARO_BUILD_APPS=OFF -DCHIARO_PYTHON=OFF
	# Only the targets and what they link (not the studio's or the farm's library).
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target $(addprefix fuzz_,$(FUZZ_TARGETS))

fuzz: fuzz-build
	FUZZ_SEED=$(FUZZ_SEED) FUZZ_JOBS=$(JOBS) tests/fuzz/run.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

bench: build
	$(BUILD)/bin/pattern_bench
	$(BUILD)/bin/soften_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
	$(BUILD)/bin/animate_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
	$(BUILD)/bin/render_bench

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) out
