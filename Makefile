# dacpaint: one Makefile for the freestanding core, the host libraries, the programs, the tests and the cross builds.
#
# Layout it relies on (modules are discovered, not listed):
#   src/cereb, src/reactive, src/context, src/skin, src/vision, src/link  freestanding core  -> build/lib/libdacpaint_core.a (strict C99 flags)
#   src/<other>/*.c|*.cpp        host modules       -> build/lib/libdacpaint.a
#   apps/<name>.c                programs           -> build/bin/<name>
#   tests/test_<module>.c|.cpp   one CUnit suite per module -> build/tests/test_<module>
#   tests/support/*.c|*.cpp      shared test code (reference models, helpers), linked into every test
#   mk/*.mk                      per-area additions (cross builds, benchmarks, fuzzing, ...)
# Quiet unless V=1. Warnings are errors. SAN=1 builds the same tree with ASan + UBSan.

.DEFAULT_GOAL := all
.SUFFIXES:
.DELETE_ON_ERROR:

V ?= 0
Q := $(if $(filter 1,$(V)),,@)
SAN ?= 0
BUILD ?= $(if $(filter 1,$(SAN)),build/asan,build)

CC  ?= cc
CXX ?= c++
AR  ?= ar
ifeq ($(origin CC),default)
CC := gcc
endif
ifeq ($(origin CXX),default)
CXX := g++
endif

# Packages first: every goal but clean and format needs them, and the pkg-config flags below are read
# when this file is parsed, so the check runs here (once; sub-makes inherit DP_DEPS_CHECKED). A run (make,
# make all, make run, make results) needs only the run set; every other goal the test set too (scripts/deps.sh).
DP_RUN_GOALS := all run results
ifeq ($(filter-out clean format deps,$(MAKECMDGOALS))$(if $(MAKECMDGOALS),,all),)
else ifndef DP_DEPS_CHECKED
DP_DEPS_SET := $(if $(filter-out $(DP_RUN_GOALS),$(MAKECMDGOALS)),test,run)
DP_DEPS_STATUS := $(shell sh scripts/deps.sh $(DP_DEPS_SET) >&2; echo $$?)
ifneq ($(DP_DEPS_STATUS),0)
$(error dacpaint: the packages above are missing)
endif
export DP_DEPS_CHECKED := 1
endif

HOST_PKGS := box2d osmesa yaml-0.1 libpng libmicrohttpd
# OSMesa is opened with dlopen at the first picture (src/render/gl_osmesa.c): its headers, not its library.
LINK_PKGS := $(filter-out osmesa,$(HOST_PKGS))
TEST_PKGS := cunit eigen3

CORE_DIRS := src/cereb src/reactive src/context src/skin src/vision src/link
HOST_DIRS := $(filter-out $(CORE_DIRS),$(patsubst %/,%,$(sort $(dir $(wildcard src/*/*.c src/*/*.cpp)))))

CORE_SRCS := $(foreach d,$(CORE_DIRS),$(wildcard $(d)/*.c))
HOST_SRCS := $(foreach d,$(HOST_DIRS),$(wildcard $(d)/*.c $(d)/*.cpp))
APP_SRCS  := $(wildcard apps/*.c)
TEST_SRCS := $(wildcard tests/test_*.c tests/test_*.cpp)
BENCH_SRCS := $(wildcard bench/bench_*.c bench/bench_*.cpp)
SUPP_SRCS := $(wildcard tests/support/*.c tests/support/*.cpp)

obj = $(patsubst %,$(BUILD)/obj/%.o,$(basename $(1)))

# The host's core: the plain C, except where a tuned variant replaces a file on this host's architecture (its own
# file in an arch folder, held to the plain one bit for bit by tests/test_cereb.c; the cross targets' variants are
# in mk/cross.mk). x86-64: the SSE2 bases loop (SSE2 is the architecture's baseline: no -m flag needed).
HOST_MACHINE := $(shell $(CC) -dumpmachine 2>/dev/null)
HOST_TUNED := $(if $(filter x86_64-%,$(HOST_MACHINE)),src/cereb/cereb_bases.c:src/cereb/x86/cereb_bases_sse2.c)
CORE_HOST_SRCS := $(filter-out $(foreach p,$(HOST_TUNED),$(word 1,$(subst :, ,$(p)))),$(CORE_SRCS)) \
                  $(foreach p,$(HOST_TUNED),$(word 2,$(subst :, ,$(p))))
CORE_OBJS := $(call obj,$(CORE_HOST_SRCS))
HOST_OBJS := $(call obj,$(HOST_SRCS))
SUPP_OBJS := $(call obj,$(SUPP_SRCS))
APP_OBJS  := $(call obj,$(APP_SRCS))
TEST_OBJS := $(call obj,$(TEST_SRCS))
BENCH_OBJS := $(call obj,$(BENCH_SRCS))
APPS      := $(patsubst apps/%.c,$(BUILD)/bin/%,$(APP_SRCS))
TESTS     := $(patsubst tests/%,$(BUILD)/tests/%,$(basename $(TEST_SRCS)))
BENCHES   := $(patsubst bench/%,$(BUILD)/bench/%,$(basename $(BENCH_SRCS)))

CORE_LIB := $(BUILD)/lib/libdacpaint_core.a
HOST_LIB := $(BUILD)/lib/libdacpaint.a

# Reproducible doubles: no FMA contraction, no -march=native.
OPT      ?= -O2
WARN     := -Wall -Wextra -Werror -Wshadow
CORE_WARN := $(WARN) -std=c99 -pedantic -Wconversion -Wsign-conversion -Wmissing-prototypes -Wstrict-prototypes
SANITIZE := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
SANFLAGS := $(if $(filter 1,$(SAN)),$(SANITIZE))
# Position-independent objects, so that both libraries also link into shared objects (the Python extension,
# mk/python.mk); -fno-semantic-interposition keeps the code of -fPIE (same inlining, same instruction counts).
PIC      := -fPIC -fno-semantic-interposition
COMMON   := $(OPT) -g -ffp-contract=off $(PIC) -Iinclude -MMD -MP $(SANFLAGS)
PKG_CFLAGS := $(shell pkg-config --cflags $(HOST_PKGS) 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs $(LINK_PKGS) 2>/dev/null) -ldl -lpthread
# The test set's packages (CUnit, Eigen), asked for on their own: on a machine with the run set only they are
# absent and the flags empty, and the libraries and programs build all the same (only tests/ uses them).
TEST_CFLAGS := $(shell pkg-config --cflags $(TEST_PKGS) 2>/dev/null)
TEST_LIBS  := $(shell pkg-config --libs cunit 2>/dev/null)

CORE_CFLAGS := $(COMMON) $(CORE_WARN) -ffreestanding
HOST_CFLAGS := $(COMMON) $(WARN) -std=c11 -Wmissing-prototypes -D_POSIX_C_SOURCE=200809L $(PKG_CFLAGS) $(TEST_CFLAGS)
HOST_CXXFLAGS := $(COMMON) $(WARN) -std=c++17 $(PKG_CFLAGS) $(TEST_CFLAGS)
LDLIBS := $(PKG_LIBS) -lstdc++ -lm

.PHONY: FORCE all deps run tests run-suites run-tests test test-all test-host test-san bench cross install uninstall \
        clean format

all: $(CORE_LIB) $(HOST_LIB) $(APPS)

# Explicitly: install what the machine lacks (every other goal does it first, see the top of this file).
deps:
	$(Q)sh scripts/deps.sh

# The core's strict flags for the three core folders (a static pattern rule: it wins over the host rules below).
$(CORE_OBJS): $(BUILD)/obj/%.o: %.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC    $<")
	$(Q)$(CC) $(CORE_CFLAGS) -c $< -o $@
$(BUILD)/obj/src/link/%.o: src/link/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC    $<")
	$(Q)$(CC) $(CORE_CFLAGS) -c $< -o $@
$(BUILD)/obj/src/skin/%.o: src/skin/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC    $<")
	$(Q)$(CC) $(CORE_CFLAGS) -c $< -o $@
$(BUILD)/obj/%.o: %.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC    $<")
	$(Q)$(CC) $(HOST_CFLAGS) -c $< -o $@
$(BUILD)/obj/%.o: %.cpp
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CXX   $<")
	$(Q)$(CXX) $(HOST_CXXFLAGS) -c $< -o $@

# The objects depend on the flags they were built with, so that a change of flags (PIC, OPT) rebuilds them.
FLAGS_STAMP := $(BUILD)/flags.stamp
FLAGS_NOW := $(CORE_CFLAGS) | $(HOST_CFLAGS) | $(HOST_CXXFLAGS)
$(FLAGS_STAMP): FORCE
	@mkdir -p $(@D)
	$(Q)if [ "$$(cat $@ 2>/dev/null)" != '$(FLAGS_NOW)' ]; then printf '%s\n' '$(FLAGS_NOW)' > $@; fi
# Naming every object here also keeps make from deleting the programs' and suites' objects as intermediates.
$(CORE_OBJS) $(HOST_OBJS) $(SUPP_OBJS) $(APP_OBJS) $(TEST_OBJS) $(BENCH_OBJS): $(FLAGS_STAMP)
FORCE:

$(CORE_LIB): $(CORE_OBJS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  AR    $@")
	$(Q)rm -f $@ && $(AR) rcs $@ $^
$(HOST_LIB): $(HOST_OBJS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  AR    $@")
	$(Q)rm -f $@ && $(AR) rcs $@ $(if $^,$^,)

$(BUILD)/bin/%: $(BUILD)/obj/apps/%.o $(HOST_LIB) $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LD    $@")
	$(Q)$(CXX) $(SANFLAGS) -o $@ $< -Wl,--start-group $(HOST_LIB) $(CORE_LIB) -Wl,--end-group $(LDLIBS)

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(SUPP_OBJS) $(HOST_LIB) $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LD    $@")
	$(Q)$(CXX) $(SANFLAGS) -o $@ $< $(SUPP_OBJS) -Wl,--start-group $(HOST_LIB) $(CORE_LIB) -Wl,--end-group $(TEST_LIBS) $(LDLIBS)

$(BUILD)/bench/%: $(BUILD)/obj/bench/%.o $(HOST_LIB) $(CORE_LIB)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LD    $@")
	$(Q)$(CXX) $(SANFLAGS) -o $@ $< -Wl,--start-group $(HOST_LIB) $(CORE_LIB) -Wl,--end-group $(LDLIBS)

tests: $(TESTS) $(APPS)

# Every bench program prints `BENCH <name> <value> <unit>` lines; scripts/bench.sh adds the instruction counts.
bench: all $(BENCHES)
	$(Q)BUILD=$(BUILD) sh scripts/bench.sh $(BENCHES)

# Each suite runs from the top of the tree (tests find configs/ and build/bin/ from there).
# ASan: only OSMesa's own leaks are suppressed, by library name.
export LSAN_OPTIONS := suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS := print_stacktrace=1:halt_on_error=1
export GALLIUM_DRIVER := llvmpipe
# make test's record (docs/reliability.md, "Counting what ran"): each suite's log and result line go under one
# folder of this build, whichever pass wrote them (host, SAN=1, mk/*.mk's checks): DIR/<pass>/<suite>.log and .res,
# made by scripts/test_suite.sh and added up by scripts/test_report.sh. Sub-makes inherit the folder.
export DP_TEST_LOGS ?= $(abspath $(BUILD))/test-logs
DP_PASS := $(if $(filter 1,$(SAN)),san,host)
# The suites that need more than the host's compilers (mk/cross.mk: firmware under QEMU) run from a target of
# their own, which builds what they need; every other suite builds and runs with the host alone (run-suites).
SUITES_ELSEWHERE ?=
HOST_SUITES = $(filter-out $(SUITES_ELSEWHERE),$(TESTS))
# Runs the suites $(1) one after the other, each to its end whatever the others did; fails if one failed.
run_suites = fail=0; for t in $(1); do echo "== $$t"; \
  DP_BIN=$(BUILD)/bin sh scripts/test_suite.sh run $(DP_TEST_LOGS)/$(DP_PASS) $$(basename $$t) $$t || fail=1; done; \
  if [ $$fail -ne 0 ]; then echo "dacpaint: some suites failed ($(BUILD))"; exit 1; fi
run-suites: tests
	$(Q)$(call run_suites,$(HOST_SUITES))
# One pass (host or SAN=1): the host suites and what mk/*.mk adds (run-tests: ...).
run-tests: run-suites

test-host:
	$(Q)$(MAKE) --no-print-directory SAN=0 run-tests
test-san:
	$(Q)$(MAKE) --no-print-directory SAN=1 run-tests

# Every pass: host, sanitizers, and what mk/*.mk adds (test-all: ..., each adding its checks to SCRIPT_CHECKS).
test-all: test-host test-san
# What make test expects a result of: a suite with none (not built, stopped early) counts as failed.
TEST_EXPECT = $(foreach p,host san,$(addprefix $(p)/,$(notdir $(TESTS)))) $(addprefix scripts/,$(SCRIPT_CHECKS))

# The machine as the tests found it (docs/reliability.md, "Output files"): /dev/null is a character device and
# no temporary (*.tmp.*) is in /dev, checked before anything of the suite starts and after all of it ended
# (test has no prerequisites: its recipe's lines run in order whatever -j says; the suite is a sub-make).
dp_guard = [ -c /dev/null ] && [ -z "$$(find /dev -xdev -name '*.tmp.*' 2>/dev/null | head -1)" ] || \
  { echo "dacpaint: make test, $(1): /dev/null must stay a character device and no *.tmp.* may be in /dev" \
  "(tests write only under their own mkdtemp folder; devices are written through, never replaced)"; exit 1; }
# Every suite runs to its end (-k), then one closing line counts what ran, from this run's results only.
test:
	$(Q)$(call dp_guard,before the suite)
	$(Q)rm -rf $(DP_TEST_LOGS)
	$(Q)$(MAKE) --no-print-directory -k test-all; rc=$$?; \
	  sh scripts/test_report.sh $(DP_TEST_LOGS) $(TEST_EXPECT) || rc=1; \
	  $(call dp_guard,after the suite); exit $$rc

run: all
	$(Q)$(BUILD)/bin/paint_sim --out out

clean:
	rm -rf build out

format:
	clang-format -i $(CORE_SRCS) $(HOST_SRCS) $(APP_SRCS) $(TEST_SRCS) $(SUPP_SRCS) include/dacpaint/*.h

-include mk/*.mk
-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
