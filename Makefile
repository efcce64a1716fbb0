# amd_ao: `make demo` (AO of a built-in scene -> ao.png) and `make test` (everything).
# Both install the Debian packages they need when missing (as root, like CI).

CARGO   ?= cargo
FEATURES = --features testkit
DEB_PKGS = mesa-vulkan-drivers libvulkan1 libvulkan-dev glslang-tools spirv-tools vulkan-validationlayers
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
# SPIR-V freshness, spirv-val, exported symbols, and the C harness.
test: deps check-spirv test-rust check-symbols ctest
	@echo "make test: all checks passed"

test-rust:
	VK_ICD_FILENAMES=$${VK_ICD_FILENAMES:-$(LVP_ICD)} AMD_AO_VALIDATION=1 \
	  $(CARGO) test --release $(FEATURES) -- --test-threads=1

# Rebuilds the SPIR-V into a scratch folder and fails on a diff with the committed modules;
# spirv/build.sh runs spirv-val on each.
check-spirv:
	@tmp=$$(mktemp -d); cp spirv/*.glsl spirv/*.comp spirv/*.vert spirv/*.frag spirv/build.sh $$tmp/; \
	bash $$tmp/build.sh && for f in spirv/*.spv; do \
	  cmp -s $$f $$tmp/$$(basename $$f) || { echo "$$f is stale: run make spirv and commit"; rm -rf $$tmp; exit 1; }; \
	done; rm -rf $$tmp; echo "check-spirv: committed SPIR-V is fresh and valid"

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

bench: deps
	$(CARGO) run --release $(FEATURES) --example bench

# Regenerate the committed generated files.
header:
	AMD_AO_WRITE_HEADER=1 $(CARGO) build --release
spirv:
	bash spirv/build.sh

clean:
	$(CARGO) clean
	-$(MAKE) -C ctest clean
