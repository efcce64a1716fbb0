# amd_ao: `make demo` (AO of a built-in scene -> ao.png) and `make test` (everything).
# Both install the Debian packages they need when missing (as root, like CI).

CARGO   ?= cargo
FEATURES = --features testkit
DEB_PKGS = mesa-vulkan-drivers libvulkan1 libvulkan-dev glslang-tools spirv-tools vulkan-validationlayers pkgconf valgrind
LVP_ICD  = /usr/share/vulkan/icd.d/lvp_icd.x86_64.json

.PHONY: all deps build demo test test-rust check-spirv check-symbols ctest bench header spirv clean

all: build

deps:
	@missing=""; for p in $(DEB_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing; \
	  else sudo apt-get update -q && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing; fi; \
	fi

# cargo writes libamd_ao.so; programs linked against it look for its soname libamd_ao.so.0.
build: deps
	$(CARGO) build --release
	ln -sf libamd_ao.so target/release/libamd_ao.so.0

# The demo: the room scene at 1920x1080 on the embedded device (AMD_AO_DEVICE picks another).
demo: deps
	$(CARGO) run --release $(FEATURES) --example demo -- ao.png

# Every test: Rust unit + GPU-vs-reference tests (validation layer on, lavapipe), header and
# SPIR-V freshness, spirv-val, exported symbols, the C programs (also under Valgrind and
# AddressSanitizer), the README's C integration run, and the installed library used through
# pkg-config.
test: deps check-spirv test-rust check-symbols ctest readme-run check-install ctest-asan
	@echo "make test: all checks passed"

test-rust:
	VK_ICD_FILENAMES=$${VK_ICD_FILENAMES:-$(LVP_ICD)} AMD_AO_VALIDATION=1 \
	  $(CARGO) test --release $(FEATURES) -- --test-threads=1

# Rebuilds the SPIR-V of both shader folders (spirv/: the library's, benches/shaders/: the
# benchmarks') into a scratch copy and fails on a module that differs from the committed one,
# is missing, or is built but not committed; each build.sh runs spirv-val on every module.
SPIRV_DIRS = spirv benches/shaders
check-spirv:
	@set -e; tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	for d in $(SPIRV_DIRS); do mkdir -p $$tmp/$$d; cp $$d/build.sh $$(ls $$d/*.glsl $$d/*.comp $$d/*.vert $$d/*.frag 2>/dev/null) $$tmp/$$d/; done; \
	for d in $(SPIRV_DIRS); do bash $$tmp/$$d/build.sh; done; \
	stale=""; for d in $(SPIRV_DIRS); do \
	  for f in $$d/*.spv; do cmp -s $$f $$tmp/$$f || stale="$$stale $$f"; done; \
	  for f in $$tmp/$$d/*.spv; do test -f $$d/$$(basename $$f) || stale="$$stale $$d/$$(basename $$f)(not committed)"; done; \
	done; \
	if [ -n "$$stale" ]; then echo "stale SPIR-V:$$stale: run make spirv and commit"; exit 1; fi; \
	echo "check-spirv: committed SPIR-V in $(SPIRV_DIRS) is fresh and valid"

# Only AO_* symbols are exported; the soname is versioned.
check-symbols: build
	@bad=$$(nm -D --defined-only target/release/libamd_ao.so | awk '{print $$3}' | grep -v '^AO_' || true); \
	if [ -n "$$bad" ]; then echo "unexpected exported symbols:"; echo "$$bad"; exit 1; fi; \
	readelf -d target/release/libamd_ao.so | grep -q 'SONAME.*libamd_ao.so.0' || { echo "no soname"; exit 1; }; \
	echo "check-symbols: only AO_* exported, soname libamd_ao.so.0"

# The C harness, then once more under Valgrind (memcheck, definite leaks are errors).
ctest: build
	VK_ICD_FILENAMES=$${VK_ICD_FILENAMES:-$(LVP_ICD)} $(MAKE) -C ctest run LIBDIR=$(CURDIR)/target/release INCDIR=$(CURDIR)/include
	VK_ICD_FILENAMES=$${VK_ICD_FILENAMES:-$(LVP_ICD)} $(MAKE) -C ctest valgrind LIBDIR=$(CURDIR)/target/release INCDIR=$(CURDIR)/include

# The README's C integration, cut out of README.md as it stands, built with the header's own
# flags and linked with tests/readme_main.c (the engine: device, images, frames, checks of the
# AO) and the library; run on lavapipe with the validation layer.
.PHONY: readme-run
readme-run: build
	@set -e; tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	awk '/^```c$$/ {on = 1; next} on && /^```$$/ {on = 0} on' README.md > $$tmp/readme_example.c; \
	test -s $$tmp/readme_example.c || { echo "readme-run: no C block in README.md"; exit 1; }; \
	$(CC) -std=c99 -Wall -Wextra -Werror -pedantic -O2 -Iinclude -Ictest -o $$tmp/readme \
	  tests/readme_main.c $$tmp/readme_example.c ctest/vkutil.c \
	  -L$(AO_RELEASE) -lamd_ao -Wl,-rpath,$(AO_RELEASE) -lvulkan -lm; \
	VK_ICD_FILENAMES=$${VK_ICD_FILENAMES:-$(LVP_ICD)} $$tmp/readme

# The timing tables (with the skip ratios), then the floors and the naive kernel on the same
# device, so that every skip and floor ratio comes from one `make bench`.
bench: deps
	$(CARGO) run --release $(FEATURES) --example bench
	$(CARGO) run --release $(FEATURES) --example bench_floor

# Run time against error against the ray-traced ground truth, every method in one run (HDAO's
# matrix, GTAO's slices x steps x thickness x denoise, all white, the constant true mean, the
# tutorial SSAO, the XeGTAO-style GTAO): CSV, markdown, plots in docs/tradeoff/full (1920x1080: HDAO alone about an hour
# on llvmpipe, GTAO's grid hours with its kernel before the depth MIP chain);
# TRADEOFF_ARGS=--quick: docs/tradeoff/quick (480x270, minutes).
.PHONY: tradeoff tune-gtao
tradeoff: deps
	$(CARGO) run --release $(FEATURES) --example tradeoff -- $(TRADEOFF_ARGS)

# The GTAO presets: the GTAO sweep timed and scored on the tuning scenes at 1920x1080, the presets
# picked on its time-vs-PSNR front and reported on the held-out scenes; prints GTAO_TUNED for
# src/presets.rs and writes docs/tradeoff/tune_gtao.md (TUNE_ARGS=--quick: the coarse grid).
tune-gtao: deps
	$(CARGO) run --release $(FEATURES) --example tune -- --gtao --size 1920x1080 --out docs/tradeoff/tune_gtao.md $(TUNE_ARGS)

# ---- Installing: `make install` (PREFIX=/usr/local, DESTDIR for staging), `make uninstall` ----
# The library is installed as libamd_ao.so.MAJOR.MINOR.PATCH (Cargo.toml's version) with the
# soname link libamd_ao.so.MAJOR and the development link libamd_ao.so; AMD_AO.h and amd_ao.pc
# (from amd_ao.pc.in) beside it. libdir / includedir may be given (e.g. lib/x86_64-linux-gnu).
PREFIX     ?= /usr/local
libdir     ?= $(PREFIX)/lib
includedir ?= $(PREFIX)/include
LDCONFIG   ?= ldconfig
AO_VERSION := $(shell sed -n 's/^version = "\([0-9]*\.[0-9]*\.[0-9]*\)"$$/\1/p' Cargo.toml | head -n 1)
AO_MAJOR   := $(firstword $(subst ., ,$(AO_VERSION)))
AO_REAL    := libamd_ao.so.$(AO_VERSION)
AO_SONAME  := libamd_ao.so.$(AO_MAJOR)
# cargo's output folder (CARGO_TARGET_DIR, as cargo reads it, else target).
AO_RELEASE := $(abspath $(or $(CARGO_TARGET_DIR),target)/release)

.PHONY: install uninstall check-install ctest-asan
install: build
	install -d $(DESTDIR)$(includedir) $(DESTDIR)$(libdir)/pkgconfig
	install -m 644 include/AMD_AO.h $(DESTDIR)$(includedir)/AMD_AO.h
	install -m 755 $(AO_RELEASE)/libamd_ao.so $(DESTDIR)$(libdir)/$(AO_REAL)
	ln -sfn $(AO_REAL) $(DESTDIR)$(libdir)/$(AO_SONAME)
	ln -sfn $(AO_SONAME) $(DESTDIR)$(libdir)/libamd_ao.so
	sed -e 's|@PREFIX@|$(PREFIX)|' -e 's|@LIBDIR@|$(libdir)|' -e 's|@INCLUDEDIR@|$(includedir)|' \
	    -e 's|@VERSION@|$(AO_VERSION)|' amd_ao.pc.in > $(DESTDIR)$(libdir)/pkgconfig/amd_ao.pc
	chmod 644 $(DESTDIR)$(libdir)/pkgconfig/amd_ao.pc
	@if [ -z "$(DESTDIR)" ] && [ "$$(id -u)" = 0 ]; then $(LDCONFIG) || true; fi

uninstall:
	rm -f $(DESTDIR)$(includedir)/AMD_AO.h $(DESTDIR)$(libdir)/pkgconfig/amd_ao.pc \
	      $(DESTDIR)$(libdir)/libamd_ao.so $(DESTDIR)$(libdir)/$(AO_SONAME) $(DESTDIR)$(libdir)/$(AO_REAL)

# Installs into a scratch prefix and uses it as a program would: ctest/installed.c built with
# only `pkg-config --cflags --libs amd_ao`, run on lavapipe with LD_LIBRARY_PATH (no rpath),
# NEEDing the soname; then a DESTDIR staging install and uninstall leave nothing behind.
check-install: build
	@set -e; start=$$(date +%s); tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	p=$$tmp/prefix; lib=$$p/lib; \
	$(MAKE) --no-print-directory -o build install PREFIX=$$p DESTDIR= LDCONFIG=true >/dev/null; \
	test -f $$lib/$(AO_REAL) && test ! -L $$lib/$(AO_REAL) || { echo "check-install: $(AO_REAL) is not a file"; exit 1; }; \
	test "$$(readlink $$lib/$(AO_SONAME))" = $(AO_REAL) && test "$$(readlink $$lib/libamd_ao.so)" = $(AO_SONAME) \
	  || { echo "check-install: wrong links in $$lib"; ls -l $$lib; exit 1; }; \
	readelf -d $$lib/$(AO_REAL) | grep -q 'SONAME.*\[$(AO_SONAME)\]' || { echo "check-install: soname is not $(AO_SONAME)"; exit 1; }; \
	export PKG_CONFIG_PATH=$$lib/pkgconfig; \
	v=$$(pkg-config --modversion amd_ao); \
	test "$$v" = "$(AO_VERSION)" || { echo "check-install: amd_ao.pc says $$v, Cargo.toml $(AO_VERSION)"; exit 1; }; \
	flags=$$(pkg-config --cflags --libs amd_ao); echo "check-install: pkg-config --cflags --libs amd_ao: $$flags"; \
	$(CC) -std=c99 -Wall -Wextra -Werror -pedantic -O2 -DAO_EXPECT_VERSION="\"$$v\"" -o $$tmp/installed ctest/installed.c $$flags; \
	readelf -d $$tmp/installed | grep -q 'NEEDED.*\[$(AO_SONAME)\]' || { echo "check-install: the program does not NEED $(AO_SONAME)"; exit 1; }; \
	if readelf -d $$tmp/installed | grep -Eq 'RPATH|RUNPATH'; then echo "check-install: the program has an rpath"; exit 1; fi; \
	LD_LIBRARY_PATH=$$lib ldd $$tmp/installed | grep -q "$(AO_SONAME) => $$lib/$(AO_SONAME)" \
	  || { echo "check-install: $(AO_SONAME) does not resolve into $$lib"; exit 1; }; \
	VK_ICD_FILENAMES=$${VK_ICD_FILENAMES:-$(LVP_ICD)} LD_LIBRARY_PATH=$$lib $$tmp/installed; \
	$(MAKE) --no-print-directory uninstall PREFIX=$$p DESTDIR= >/dev/null; \
	left=$$(find $$p ! -type d); test -z "$$left" || { echo "check-install: uninstall left $$left"; exit 1; }; \
	$(MAKE) --no-print-directory -o build install PREFIX=/opt/amd_ao DESTDIR=$$tmp/stage >/dev/null; \
	grep -qx 'prefix=/opt/amd_ao' $$tmp/stage/opt/amd_ao/lib/pkgconfig/amd_ao.pc && test -f $$tmp/stage/opt/amd_ao/include/AMD_AO.h \
	  && test -L $$tmp/stage/opt/amd_ao/lib/libamd_ao.so || { echo "check-install: DESTDIR install is wrong"; exit 1; }; \
	$(MAKE) --no-print-directory uninstall PREFIX=/opt/amd_ao DESTDIR=$$tmp/stage >/dev/null; \
	left=$$(find $$tmp/stage ! -type d); test -z "$$left" || { echo "check-install: DESTDIR uninstall left $$left"; exit 1; }; \
	echo "check-install: install, pkg-config build, run and uninstall passed ($$(( $$(date +%s) - start )) s)"

# The C harness and ctest/threads.c under AddressSanitizer + LeakSanitizer (ctest/lsan.supp:
# leaks inside the validation layer only), against the release library.
ctest-asan: build
	VK_ICD_FILENAMES=$${VK_ICD_FILENAMES:-$(LVP_ICD)} $(MAKE) -C ctest asan LIBDIR=$(AO_RELEASE) INCDIR=$(CURDIR)/include

# Regenerate the committed generated files.
header:
	AMD_AO_WRITE_HEADER=1 $(CARGO) build --release
spirv:
	for d in $(SPIRV_DIRS); do bash $$d/build.sh || exit 1; done

clean:
	$(CARGO) clean
	-$(MAKE) -C ctest clean
