# Fuzzing with libFuzzer: the config loader and cereb_replay's CSV parser, built with clang, ASan and UBSan.
#
#   make fuzz                 each target for FUZZ_SECONDS (default 60 s), then a summary (runs, cov, exec/s)
#   make fuzz-short           replays the seed corpus, then FUZZ_SHORT_SECONDS (default 10 s) each; part of `make test`
#   make fuzz-cov             line coverage (llvm-cov) of the sources over the corpora
#   make build/fuzz/fuzz_config    one target only
#
# The project's sources are compiled again here (not taken from libdacpaint.a) so that the loader and
# parser carry libFuzzer's coverage instrumentation; only the files the two targets need are linked,
# which keeps Box2D and OSMesa out. New inputs libFuzzer finds go to build/fuzz/corpus/<target>/;
# the seeds in fuzz/corpus/<target>/ are only read. Crashes are written to build/fuzz/artifacts/.

FUZZ_CC ?= clang
FUZZ_SECONDS ?= 60
FUZZ_SHORT_SECONDS ?= 10
FUZZ_DIR := build/fuzz
FUZZ_TARGETS := config replay
FUZZ_BINS := $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_TARGETS))

FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_COMMON := -O1 -g -ffp-contract=off -Iinclude -MMD -MP $(FUZZ_SAN) -fsanitize=fuzzer-no-link
FUZZ_HOST_CFLAGS := $(FUZZ_COMMON) $(WARN) -std=c11 -Wmissing-prototypes -D_POSIX_C_SOURCE=200809L \
  $(shell pkg-config --cflags yaml-0.1 2>/dev/null)
FUZZ_CORE_CFLAGS := $(FUZZ_COMMON) $(CORE_WARN) -ffreestanding

# What the loader links against: shape checks, the arm's steps rule, the config map (and the defs it fills:
# kinematics, teacher with its rng, the skin and the camera defs), coeffs, the assert hook.
FUZZ_LIB_SRCS := src/config/config.c src/config/config_load.c src/config/config_write.c src/num/num.c \
  src/coeffs/coeffs.c src/sim2d/shape.c src/sim2d/arm2d_def.c src/sim2d/rng.c src/sim2d/teacher.c \
  src/icub_kin/icub_kin.c src/experiment/config_map.c src/util/assert.c src/util/error.c src/util/file_read.c src/cereb/cereb.c src/cereb/cereb_bases.c \
  src/replay/replay.c src/render/camera_def.c src/sim2d/skin_sim.c src/sim2d/skin_layout.c src/skin/skin_decode.c src/skin/skin_geom.c src/skin/skin_modules.c
FUZZ_LIB_OBJS := $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(FUZZ_LIB_SRCS))
FUZZ_OBJS := $(FUZZ_LIB_OBJS) $(patsubst %,$(FUZZ_DIR)/obj/fuzz/fuzz_%.o,$(FUZZ_TARGETS))
FUZZ_LIBS := $(shell pkg-config --libs yaml-0.1 2>/dev/null) -lm

# libFuzzer options shared by the long and the short runs; the working corpus comes first (it is written).
FUZZ_OPTS = -timeout=5 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
  -artifact_prefix=$(FUZZ_DIR)/artifacts/$(1)- $(if $(wildcard fuzz/$(1).dict),-dict=fuzz/$(1).dict)

.PHONY: fuzz fuzz-short fuzz-build
# Built through pattern rules only: keep them, or make deletes them as intermediates after each link.
.SECONDARY: $(FUZZ_OBJS) $(patsubst %,$(FUZZ_DIR)/cov/fuzz_%,$(FUZZ_TARGETS))

$(FUZZ_DIR)/obj/src/cereb/%.o: src/cereb/%.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CLANG $<")
	$(Q)$(FUZZ_CC) $(FUZZ_CORE_CFLAGS) -c $< -o $@
$(FUZZ_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CLANG $<")
	$(Q)$(FUZZ_CC) $(FUZZ_HOST_CFLAGS) -c $< -o $@

$(FUZZ_DIR)/fuzz_%: $(FUZZ_DIR)/obj/fuzz/fuzz_%.o $(FUZZ_LIB_OBJS)
	@$(if $(Q),echo "  LD    $@")
	$(Q)$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer -o $@ $^ $(FUZZ_LIBS)

fuzz-build: deps $(FUZZ_BINS)

# One target: replay the seeds (each input once), then fuzz; the last stats line is the summary. Each of the two
# is one check of make test's closing line (scripts/test_suite.sh check). $(1): target, $(2): seconds.
define fuzz_run
	@mkdir -p $(FUZZ_DIR)/corpus/$(1) $(FUZZ_DIR)/artifacts
	$(Q)echo "== fuzz_$(1): seed corpus, $(words $(wildcard fuzz/corpus/$(1)/*)) inputs"; \
	  $(FUZZ_DIR)/fuzz_$(1) $(call FUZZ_OPTS,$(1)) fuzz/corpus/$(1)/* > $(FUZZ_DIR)/$(1).replay.log 2>&1; rc=$$?; \
	  [ $$rc -eq 0 ] || { tail -n 40 $(FUZZ_DIR)/$(1).replay.log; echo "fuzz_$(1): a seed input fails"; }; \
	  sh scripts/test_suite.sh check $(DP_TEST_LOGS)/scripts fuzz_$(1)_seeds $$rc
	$(Q)echo "== fuzz_$(1): $(2) s"; \
	  $(FUZZ_DIR)/fuzz_$(1) $(call FUZZ_OPTS,$(1)) -max_total_time=$(2) \
	    $(FUZZ_DIR)/corpus/$(1) fuzz/corpus/$(1) > $(FUZZ_DIR)/$(1).log 2>&1; rc=$$?; \
	  if [ $$rc -ne 0 ]; then tail -n 60 $(FUZZ_DIR)/$(1).log; \
	    echo "fuzz_$(1): FAILED, the input is in $(FUZZ_DIR)/artifacts/"; else \
	  echo "fuzz_$(1): $$(grep -E '^#[0-9]+[[:space:]]+DONE' $(FUZZ_DIR)/$(1).log | tail -n 1)"; \
	  echo "fuzz_$(1): $$(grep -E '^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)' \
	    $(FUZZ_DIR)/$(1).log | tr '\n' ' ')"; fi; \
	  sh scripts/test_suite.sh check $(DP_TEST_LOGS)/scripts fuzz_$(1)_run $$rc
endef

# Not .PHONY: make searches no pattern rules for phony targets. No file of these names is ever made.
fuzz-long-%: $(FUZZ_DIR)/fuzz_% deps
	$(call fuzz_run,$*,$(FUZZ_SECONDS))
fuzz-short-%: $(FUZZ_DIR)/fuzz_% deps
	$(call fuzz_run,$*,$(FUZZ_SHORT_SECONDS))

fuzz: $(patsubst %,fuzz-long-%,$(FUZZ_TARGETS))
fuzz-short: $(patsubst %,fuzz-short-%,$(FUZZ_TARGETS))

# Line coverage of what the corpora reach (seeds plus what fuzzing added), with clang's source-based coverage.
FUZZ_COV_DIR := $(FUZZ_DIR)/cov
FUZZ_COV_SRCS_config := src/config/config.c src/config/config_load.c src/config/config_write.c src/num/num.c \
  src/sim2d/shape.c src/sim2d/arm2d_def.c
FUZZ_COV_SRCS_replay := src/replay/replay.c src/num/num.c src/cereb/cereb.c
$(FUZZ_COV_DIR)/fuzz_%: fuzz/fuzz_%.c $(FUZZ_LIB_SRCS)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LD    $@ (coverage)")
	$(Q)$(FUZZ_CC) -O0 -g -std=c11 -D_POSIX_C_SOURCE=200809L -Iinclude -ffp-contract=off -fsanitize=fuzzer \
	  -fprofile-instr-generate -fcoverage-mapping -o $@ $^ $(FUZZ_LIBS)
# One process per input, so that an input that fails a check (it aborts) costs only its own profile.
fuzz-cov-%: $(FUZZ_COV_DIR)/fuzz_% deps
	@mkdir -p $(FUZZ_DIR)/corpus/$*
	$(Q)rm -f $(FUZZ_COV_DIR)/$*-*.profraw; failing=0; total=0; \
	  for f in $(FUZZ_DIR)/corpus/$*/* fuzz/corpus/$*/*; do \
	    [ -f "$$f" ] || continue; total=$$((total + 1)); \
	    LLVM_PROFILE_FILE=$(FUZZ_COV_DIR)/$*-%p.profraw $< "$$f" > /dev/null 2>&1 || failing=$$((failing + 1)); \
	  done; \
	  llvm-profdata merge -sparse $(FUZZ_COV_DIR)/$*-*.profraw -o $(FUZZ_COV_DIR)/$*.profdata && \
	  rm -f $(FUZZ_COV_DIR)/$*-*.profraw && \
	  echo "== fuzz_$*: line coverage over $$total inputs ($$failing fail a check)" && \
	  llvm-cov report $< -instr-profile=$(FUZZ_COV_DIR)/$*.profdata -show-region-summary=false \
	    -show-branch-summary=false -show-instantiation-summary=false $(FUZZ_COV_SRCS_$*) | grep -v '^---'
fuzz-cov: $(patsubst %,fuzz-cov-%,$(FUZZ_TARGETS))
.PHONY: fuzz-cov

test-all: fuzz-short
SCRIPT_CHECKS += $(foreach t,$(FUZZ_TARGETS),fuzz_$(t)_seeds fuzz_$(t)_run)

-include $(shell find $(FUZZ_DIR)/obj -name '*.d' 2>/dev/null)
