# C tests of amd_ao: they link the real shared library and use it as an engine would.
#
#   make            build everything (header checks, the slide, the harness)
#   make run        build, then run the slide's code and the harness on lavapipe (unless
#                   VK_ICD_FILENAMES is set)
#   make valgrind   run the harness under valgrind (slow)
#   make asan       the harness, threads, badinput and transient under AddressSanitizer +
#                   LeakSanitizer
#   make clean
#
# LIBDIR holds libamd_ao.so (default: the crate's release build), INCDIR holds AMD_AO.h.

LIBDIR ?= ../target/release
INCDIR ?= ../include
BUILD  := build

LVP_ICD := /usr/share/vulkan/icd.d/lvp_icd.x86_64.json

C_STD    := -std=c99 -Wall -Wextra -Werror -pedantic
CXX_STD  := -std=c++17 -Wall -Wextra -Werror -pedantic
OPT      ?= -O2 -g
CPPFLAGS := -I$(INCDIR)
VK_LIBS  := -lvulkan

HEADER := $(INCDIR)/AMD_AO.h
LIB    := $(LIBDIR)/libamd_ao.so

# The library's soname (libamd_ao.so.0, set by build.rs) is what the programs ask for at run
# time, but cargo writes only libamd_ao.so. Where LIBDIR has no file of that name, a link to
# the library in $(BUILD)/lib stands in for it (a second rpath, searched after LIBDIR's).
SONAME   := $(shell readelf -d $(LIB) 2>/dev/null | sed -n 's/.*Library soname: \[\(.*\)\].*/\1/p')
SOLINK   := $(if $(SONAME),$(BUILD)/lib/$(SONAME))
AO_LIBS  := -L$(LIBDIR) -lamd_ao -Wl,-rpath,$(abspath $(LIBDIR)) -Wl,-rpath,$(abspath $(BUILD)/lib)

# Runs a program on lavapipe unless the caller chose an ICD.
WITH_ICD := VK_ICD_FILENAMES="$${VK_ICD_FILENAMES:-$(LVP_ICD)}"

VALGRIND ?= valgrind
VALGRIND_FLAGS := --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
                  --suppressions=valgrind.supp --num-callers=40 --keep-debuginfo=yes

.PHONY: all run run-slide header slide harness valgrind clean FORCE

all: header slide harness

# The header alone, as C99 and as C++17: a warning is a build failure.
header: $(BUILD)/header_c99 $(BUILD)/header_cpp

slide: $(BUILD)/slide

harness: $(BUILD)/harness

$(BUILD):
	mkdir -p $@

# Changes when LIBDIR does, so that the programs are relinked (their rpath names it) and the
# soname link is re-pointed: a stale link would load another build of the library.
STAMP := $(BUILD)/libdir.stamp
$(STAMP): FORCE | $(BUILD)
	@echo '$(abspath $(LIBDIR))' | cmp -s - $@ || echo '$(abspath $(LIBDIR))' > $@

ifneq ($(SOLINK),)
$(SOLINK): $(LIB) $(STAMP)
	mkdir -p $(dir $@)
	ln -sfn $(abspath $(LIB)) $@
endif

$(LIB):
	@echo "ctest: $(LIB) is missing; build the library first (cargo build --release) or set LIBDIR" >&2
	@exit 1

$(BUILD)/header_c99: header_c99.c $(HEADER) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(CPPFLAGS) -o $@ $<

$(BUILD)/header_cpp: header_cpp.cpp $(HEADER) | $(BUILD)
	$(CXX) $(CXX_STD) $(OPT) $(CPPFLAGS) -o $@ $<

$(BUILD)/slide: slide.cpp $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CXX) $(CXX_STD) $(OPT) $(CPPFLAGS) -o $@ $< $(AO_LIBS) $(VK_LIBS)

$(BUILD)/harness: harness.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(CPPFLAGS) -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

# The slide's code first (on the embedded device; its summary line starts with "slide:"),
# then the harness, whose closing line is the last line.
run: header slide harness badinput engine threads transient
	$(WITH_ICD) ./$(BUILD)/slide
	$(WITH_ICD) ./$(BUILD)/threads
	$(WITH_ICD) ./$(BUILD)/transient
	$(WITH_ICD) ./$(BUILD)/harness
	$(MAKE) --no-print-directory check-shaders
	$(WITH_ICD) ./$(BUILD)/engine
	$(WITH_ICD) ./$(BUILD)/badinput
	$(MAKE) --no-print-directory check-badinput-table

# The bad-input table (ctest/badinput.c): every entry point given one bad value at a time, on
# the program's own device with the validation layer.
.PHONY: badinput check-badinput-table
badinput: $(BUILD)/badinput

$(BUILD)/badinput: badinput.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(CPPFLAGS) -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

# docs/bad-inputs.md carries the table (`badinput --markdown`) between a line
# <!-- bad-inputs --> and a line <!-- /bad-inputs -->. A diff fails, and so does a missing
# file or a missing marker: the table is the documented contract, so it cannot be skipped.
BAD_INPUTS_MD := ../docs/bad-inputs.md
check-badinput-table: $(BUILD)/badinput
	@if [ ! -f $(BAD_INPUTS_MD) ]; then \
	  echo "check-badinput-table: ERROR: $(BAD_INPUTS_MD) is missing" >&2; exit 1; \
	fi; \
	if ! grep -q '^<!-- bad-inputs -->$$' $(BAD_INPUTS_MD) || ! grep -q '^<!-- /bad-inputs -->$$' $(BAD_INPUTS_MD); then \
	  echo "check-badinput-table: ERROR: $(BAD_INPUTS_MD) lacks the <!-- bad-inputs --> / <!-- /bad-inputs --> markers" >&2; \
	  exit 1; \
	fi; \
	./$(BUILD)/badinput --markdown > $(BUILD)/badinput-table.raw || exit 1; \
	grep -v '^$$' $(BUILD)/badinput-table.raw > $(BUILD)/badinput-table.md; \
	sed -n '/^<!-- bad-inputs -->$$/,/^<!-- \/bad-inputs -->$$/p' $(BAD_INPUTS_MD) | sed '1d;$$d' | grep -v '^$$' \
	  > $(BUILD)/badinput-doc.md; \
	diff -u $(BUILD)/badinput-doc.md $(BUILD)/badinput-table.md || { \
	  echo "check-badinput-table: ERROR: the table in $(BAD_INPUTS_MD) differs from badinput --markdown (above)" >&2; exit 1; }; \
	echo "check-badinput-table: docs/bad-inputs.md's table matches badinput --markdown"

# The engine loop (ctest/engine.c): its own device, 3 frames in flight, 300 frames of resizes
# and toggles, loading ctest/shaders/*.spv at run time. About 7 s on lavapipe with validation.
.PHONY: engine check-shaders
engine: $(BUILD)/engine

$(BUILD)/engine: engine.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(CPPFLAGS) -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

# Rebuilds shaders/*.spv into a scratch folder (shaders/build.sh, spirv-val on each) and fails
# on a diff with the committed modules.
check-shaders:
	@tmp=$$(mktemp -d); bash shaders/build.sh $$tmp || { rm -rf $$tmp; exit 1; }; \
	for f in $$tmp/*.spv; do \
	  cmp -s $$f shaders/$$(basename $$f) || { echo "ctest/shaders/$$(basename $$f) is stale: run ctest/shaders/build.sh and commit"; rm -rf $$tmp; exit 1; }; \
	done; rm -rf $$tmp; echo "check-shaders: ctest/shaders/*.spv are fresh and valid"

# New depth and normal views every frame, a new depth image every 7th (ctest/transient.c): 500
# frames, 3 in flight, with the validation layer and without. About 7 s on lavapipe.
.PHONY: transient
transient: $(BUILD)/transient

$(BUILD)/transient: transient.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(CPPFLAGS) -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

# Several contexts on several threads (ctest/threads.c): embedded devices, then one engine
# device and queue shared under a mutex. About 0.5 s.
.PHONY: threads asan
threads: $(BUILD)/threads

$(BUILD)/threads: threads.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(CPPFLAGS) -pthread -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

# AddressSanitizer + LeakSanitizer: the C programs instrumented, against the normal release
# library (LeakSanitizer sees its allocations through malloc). asan_keep.so keeps the driver
# and the validation layer mapped after the loader's dlclose, so that leak stacks name them;
# lsan.supp hides leaks allocated inside the validation layer only (see the file).
ASAN_FLAGS := -fsanitize=address -fno-omit-frame-pointer
LIBASAN    := $(shell $(CC) -print-file-name=libasan.so)
LVP_LIB    := $(shell sed -n 's/.*"library_path": *"\(.*\)".*/\1/p' $(LVP_ICD) 2>/dev/null)
ASAN_RUN   := LD_PRELOAD="$(LIBASAN) $(abspath $(BUILD))/asan_keep.so" \
              AO_ASAN_KEEP_LOADED="$(LVP_LIB):libVkLayer_khronos_validation.so" \
              ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:exitcode=23 \
              LSAN_OPTIONS=suppressions=$(abspath lsan.supp):print_suppressions=1

$(BUILD)/asan_keep.so: asan_keep.c | $(BUILD)
	$(CC) $(C_STD) -O2 -fPIC -shared -o $@ $< -ldl

$(BUILD)/harness-asan: harness.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(ASAN_FLAGS) $(CPPFLAGS) -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

$(BUILD)/threads-asan: threads.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(ASAN_FLAGS) $(CPPFLAGS) -pthread -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

$(BUILD)/badinput-asan: badinput.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(ASAN_FLAGS) $(CPPFLAGS) -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

$(BUILD)/transient-asan: transient.c vkutil.c vkutil.h $(HEADER) $(LIB) $(SOLINK) $(STAMP) | $(BUILD)
	$(CC) $(C_STD) $(OPT) $(ASAN_FLAGS) $(CPPFLAGS) -o $@ $< vkutil.c $(AO_LIBS) $(VK_LIBS) -lm

# Here: threads 1.3 s, the harness 4.5 s, badinput 0.7 s, transient 15 s (not under Valgrind,
# where 60 frames outlast its 20 s fence timeout). The harness's watchdog gets 240 s.
asan: $(BUILD)/asan_keep.so $(BUILD)/harness-asan $(BUILD)/threads-asan $(BUILD)/badinput-asan $(BUILD)/transient-asan
	$(WITH_ICD) $(ASAN_RUN) ./$(BUILD)/threads-asan
	$(WITH_ICD) $(ASAN_RUN) ./$(BUILD)/badinput-asan
	$(WITH_ICD) $(ASAN_RUN) ./$(BUILD)/transient-asan
	$(WITH_ICD) $(ASAN_RUN) AO_HARNESS_TIMEOUT=240 ./$(BUILD)/harness-asan

run-slide: slide
	$(WITH_ICD) ./$(BUILD)/slide

# The watchdog is off: lavapipe and the validation layer are many times slower under valgrind.
valgrind: harness
	$(WITH_ICD) AO_HARNESS_TIMEOUT=0 $(VALGRIND) $(VALGRIND_FLAGS) ./$(BUILD)/harness

clean:
	rm -rf $(BUILD)
