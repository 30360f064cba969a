# Cross builds of the controller core for microcontrollers (make cross), the golden-vector firmware that
# make test runs under QEMU (tests/test_embedded.c), and the instruction counts make bench adds.
# Everything lands in build/cross/, whatever BUILD (SAN=1) is: the images do not depend on the host build.

XC := build/cross
XC_TARGETS := m0plus m3 m4 m7 rv32
XC_OPTS := Os O2

# Machine flags. The core has no floating point, so the ABI only decides what it links with: M0+ and M3 have no
# FPU (soft); M4 and M7 use the hard-float ABI with their FPU declared, as M4F/M7 firmware normally is, so the
# core's objects link into such images; scripts/cross_forbid.sh checks that they contain no FPU instruction.
XC_ARCH_m0plus := -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft
XC_ARCH_m3 := -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
XC_ARCH_m4 := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
XC_ARCH_m7 := -mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16
XC_ARCH_rv32 := -march=rv32imac -mabi=ilp32 --specs=picolibc.specs

XC_ARM := arm-none-eabi-
XC_RV := riscv64-unknown-elf-
xc_tp = $(if $(filter rv32,$(1)),$(XC_RV),$(XC_ARM))
xc_cc = $(call xc_tp,$(1))gcc

# The core's own warnings (CORE_WARN, top Makefile); -fstack-usage and the call graph feed the stack report.
# DP_ASSERT_TERSE: release images keep each assertion's file and line, not its expression's text (assert.h).
XC_CFLAGS_CORE = $(CORE_WARN) -DDP_ASSERT_TERSE -ffreestanding -Iinclude -ffunction-sections -fdata-sections \
                 -fstack-usage -fcallgraph-info=su -MMD -MP
XC_CFLAGS_FW = $(CORE_WARN) -ffreestanding -Iinclude -Itests -Ifirmware -ffunction-sections -fdata-sections -MMD -MP

# Boards: our start-up code and linker script on Cortex-M (newlib only for memset/memcpy/memcmp); picolibc's
# semihosting crt0 and linker script on RISC-V, placed where qemu-system-riscv32 -M virt -bios none starts.
XC_BOARD_arm := firmware/fw_cortexm.c
XC_BOARD_rv := firmware/fw_picolibc.c
xc_board = $(if $(filter rv32,$(1)),$(XC_BOARD_rv),$(XC_BOARD_arm))
XC_LD_arm := -nostartfiles --specs=nano.specs -T firmware/cortexm.ld -Wl,--gc-sections
XC_LD_rv := --oslib=semihost --crt0=semihost -Wl,--gc-sections \
            -Wl,--defsym=__flash=0x80000000 -Wl,--defsym=__flash_size=0x40000 \
            -Wl,--defsym=__ram=0x80200000 -Wl,--defsym=__ram_size=0x4000 -Wl,--defsym=__stack_size=0x1000
xc_ld = $(if $(filter rv32,$(1)),$(XC_LD_rv),$(XC_LD_arm))

XC_FW_COMMON := firmware/fw_util.c tests/support/golden.c tests/support/golden_context.c tests/support/golden_skin.c
XC_GOLDEN_SRCS := firmware/golden_main.c $(XC_FW_COMMON)
XC_LOAD_SRCS := firmware/load_main.c $(XC_FW_COMMON) $(XC)/gen/golden_weights.c $(XC)/gen/golden_bundle.c

# Bench images: mode (1 ctrl, 2 cereb, 3 float32 cerebellum, 4 ctrl with the contextual layer, 5 the skin decoder) and the two run
# lengths that are subtracted.
XC_BENCH_MODES := ctrl cereb f32 context skin
XC_BENCH_ID_ctrl := 1
XC_BENCH_ID_cereb := 2
XC_BENCH_ID_f32 := 3
XC_BENCH_ID_context := 4
XC_BENCH_ID_skin := 5
XC_BENCH_K_ctrl := 50 200
XC_BENCH_K_cereb := 50 200
XC_BENCH_K_f32 := 10 40
XC_BENCH_K_context := 50 200
XC_BENCH_K_skin := 50 200
# Fixed point at both levels; the float32 comparison at -O2, against the fixed-point -O2 figures.
xc_bench_opts = $(if $(filter f32,$(1)),O2,$(XC_OPTS))

xc_objs = $(patsubst %.c,$(XC)/$(1)-$(2)/obj/%.o,$(3))

# The core's sources per target: the plain C everywhere, except where a tuned variant replaces a file (its own
# file beside it in an arch folder, tested bit for bit against the plain one: XC_TUNED_IMAGES below).
XC_DSP_TUNED := src/cereb/cereb_bases.c:src/cereb/armv7m/cereb_bases_dsp.c src/skin/skin_modules.c:src/skin/armv7m/skin_modules_dsp.c
XC_M0_TUNED := src/cereb/cereb_bases.c:src/cereb/armv6m/cereb_bases_m0.c
xc_tuned = $(if $(filter m4 m7,$(1)),$(XC_DSP_TUNED),$(if $(filter m0plus,$(1)),$(XC_M0_TUNED)))
# The link's framing (src/link) is core code too, but only the HIL images link it (mk/hil.mk): the core's figures
# stay the controller's.
xc_core_srcs = $(filter-out $(foreach p,$(call xc_tuned,$(1)),$(word 1,$(subst :, ,$(p)))) src/link/%,$(CORE_SRCS)) \
               $(foreach p,$(call xc_tuned,$(1)),$(word 2,$(subst :, ,$(p))))

define XC_RULES
XC_CORE_OBJS_$(1)_$(2) := $$(call xc_objs,$(1),$(2),$$(call xc_core_srcs,$(1)))
XC_GOLDEN_OBJS_$(1)_$(2) := $$(call xc_objs,$(1),$(2),$$(XC_GOLDEN_SRCS) $$(call xc_board,$(1)))
XC_LOAD_OBJS_$(1)_$(2) := $$(call xc_objs,$(1),$(2),$$(XC_LOAD_SRCS) $$(call xc_board,$(1)))

$(XC)/$(1)-$(2)/obj/src/%.o: src/%.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  XCC   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(XC_CFLAGS_CORE) -c $$< -o $$@
$(XC)/$(1)-$(2)/obj/%.o: %.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  XCC   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(XC_CFLAGS_FW) -c $$< -o $$@
$(XC)/$(1)-$(2)/golden.elf: $$(XC_GOLDEN_OBJS_$(1)_$(2)) $$(XC_CORE_OBJS_$(1)_$(2)) firmware/cortexm.ld
	@$$(if $$(Q),echo "  XLD   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(call xc_ld,$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ $$(filter %.o,$$^)
# The list scripts/cross_core.sh reads: this target's core objects (never a stale object of another variant).
$(XC)/$(1)-$(2)/core.list: mk/cross.mk $$(XC_CORE_OBJS_$(1)_$(2))
	$$(Q)printf '%s\n' $$(XC_CORE_OBJS_$(1)_$(2)) > $$@
$(XC)/$(1)-$(2)/load.elf: $$(XC_LOAD_OBJS_$(1)_$(2)) $$(XC_CORE_OBJS_$(1)_$(2)) firmware/cortexm.ld
	@$$(if $$(Q),echo "  XLD   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(call xc_ld,$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ $$(filter %.o,$$^)
endef
$(foreach t,$(XC_TARGETS),$(foreach o,$(XC_OPTS),$(eval $(call XC_RULES,$(t),$(o)))))

# One bench image: target, opt, mode, run length.
define XC_BENCH_RULES
$(XC)/$(1)-$(2)/obj/bench-$(3)-$(4).o: firmware/bench_main.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  XCC   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(XC_CFLAGS_FW) -DDP_BENCH_MODE=$$(XC_BENCH_ID_$(3)) \
	  -DDP_BENCH_STEPS=$(4) -c $$< -o $$@
$(XC)/$(1)-$(2)/bench-$(3)-$(4).elf: $(XC)/$(1)-$(2)/obj/bench-$(3)-$(4).o \
    $$(call xc_objs,$(1),$(2),$$(XC_FW_COMMON) firmware/cereb_f32.c $$(call xc_board,$(1))) \
    $$(XC_CORE_OBJS_$(1)_$(2)) firmware/cortexm.ld
	@$$(if $$(Q),echo "  XLD   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(call xc_ld,$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ $$(filter %.o,$$^)
XC_BENCH_ELFS += $(XC)/$(1)-$(2)/bench-$(3)-$(4).elf
endef
$(foreach t,$(XC_TARGETS),$(foreach m,$(XC_BENCH_MODES),$(foreach o,$(call xc_bench_opts,$(m)),\
  $(foreach k,$(XC_BENCH_K_$(m)),$(eval $(call XC_BENCH_RULES,$(t),$(o),$(m),$(k)))))))

# Host tools, built from the sources with the host compiler (independent of the host library and of SAN).
XC_HOST_CFLAGS = -O2 -std=c11 -Wall -Wextra -Werror -Iinclude -Itests -MMD -MP
$(XC)/host/obj/%.o: %.c
	@mkdir -p $(@D)
	@$(if $(Q),echo "  CC    $@")
	$(Q)$(CC) $(XC_HOST_CFLAGS) -c $< -o $@
XC_HOST_CORE := $(patsubst %.c,$(XC)/host/obj/%.o,$(CORE_SRCS) src/util/assert.c)
$(XC)/tools/weights_to_c: $(XC)/host/obj/firmware/tools/weights_to_c.o $(XC_HOST_CORE)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LD    $@")
	$(Q)$(CC) -o $@ $^
$(XC)/tools/golden_save: $(XC)/host/obj/firmware/tools/golden_save.o $(XC)/host/obj/tests/support/golden.o \
    $(XC)/host/obj/tests/support/golden_context.o $(XC_HOST_CORE)
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LD    $@")
	$(Q)$(CC) -o $@ $^

# The deployment images' weights: the golden stream's cerebellum saved on the host, turned into C.
$(XC)/gen/golden_weights.bin: $(XC)/tools/golden_save
	@mkdir -p $(@D)
	$(Q)$< $@
$(XC)/gen/golden_weights.c: $(XC)/gen/golden_weights.bin $(XC)/tools/weights_to_c
	$(Q)$(XC)/tools/weights_to_c $< dp_fw_weights $@
# With the contextual layer: its golden stream's cerebellum and layer, saved as one bundle.
$(XC)/gen/golden_bundle.bin: $(XC)/tools/golden_save
	@mkdir -p $(@D)
	$(Q)$< --context $@
$(XC)/gen/golden_bundle.c: $(XC)/gen/golden_bundle.bin $(XC)/tools/weights_to_c
	$(Q)$(XC)/tools/weights_to_c $< dp_fw_bundle $@

# The tuned variants against the plain C, on the targets that build them: firmware/tuned_main.c runs both loops
# (the cerebellum's bases loop, and the skin decoder's module pass: tests/support/tuned_check_skin.c)
# on the same random states and inputs (the plain one compiled under another name) and counts differences
# (tests/support/tuned_check.c, which the host's test_cereb also runs against the host's tuned loop).
XC_TUNED_TARGETS := m0plus m4 m7
define XC_TUNED_RULES
$(XC)/$(1)-$(2)/obj/plain/cereb_bases.o: src/cereb/cereb_bases.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  XCC   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(XC_CFLAGS_CORE) -Ddp_cereb_bases_step=dp_cereb_bases_step_plain \
	  -c $$< -o $$@
$(XC)/$(1)-$(2)/obj/plain/skin_modules.o: src/skin/skin_modules.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  XCC   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(XC_CFLAGS_CORE) -Ddp_skin_modules=dp_skin_modules_plain -c $$< -o $$@
$(XC)/$(1)-$(2)/tuned.elf: $$(call xc_objs,$(1),$(2),firmware/tuned_main.c tests/support/tuned_check.c \
    tests/support/tuned_check_skin.c $$(XC_FW_COMMON) $$(call xc_board,$(1))) \
    $(XC)/$(1)-$(2)/obj/plain/cereb_bases.o $(XC)/$(1)-$(2)/obj/plain/skin_modules.o $$(XC_CORE_OBJS_$(1)_$(2)) \
    firmware/cortexm.ld
	@$$(if $$(Q),echo "  XLD   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(call xc_ld,$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ $$(filter %.o,$$^)
XC_TUNED_ELFS += $(XC)/$(1)-$(2)/tuned.elf
endef
$(foreach t,$(XC_TUNED_TARGETS),$(foreach o,$(XC_OPTS),$(eval $(call XC_TUNED_RULES,$(t),$(o)))))

XC_DIRS := $(foreach t,$(XC_TARGETS),$(foreach o,$(XC_OPTS),$(t)-$(o)))
XC_CORE_ALL := $(foreach t,$(XC_TARGETS),$(foreach o,$(XC_OPTS),$(XC_CORE_OBJS_$(t)_$(o)) \
                 $(call xc_objs,$(t),$(o),firmware/state_size.c)))
XC_GOLDEN_ELFS := $(foreach d,$(XC_DIRS),$(XC)/$(d)/golden.elf)
XC_LOAD_ELFS := $(foreach d,$(XC_DIRS),$(XC)/$(d)/load.elf)

.PHONY: cross-firmware cross-bench run-embedded
# The table, per target and level: the core objects' .text (with the const tables) / .data / .bss, what a
# linked image keeps of them (init, step and load: the deployment image), the default config's state, and one
# dp_ctrl_step's worst stack from the static call graph. Fails on floating point, heap, stdio or division.
cross: $(XC_CORE_ALL) $(XC_GOLDEN_ELFS) $(XC_LOAD_ELFS) $(foreach d,$(XC_DIRS),$(XC)/$(d)/core.list)
	@echo "target   opt    text  data   bss  linked  state(B)  stack(B)  deepest dp_ctrl_step path (frame bytes)"
	$(Q)fail=0; for d in $(XC_DIRS); do sh scripts/cross_core.sh $${d%-*} $(XC)/$$d || fail=1; done; \
	  if [ $$fail -ne 0 ]; then echo "cross: the core failed its checks (see above)" >&2; exit 1; fi

cross-firmware: $(XC_GOLDEN_ELFS) $(XC_LOAD_ELFS) $(XC_TUNED_ELFS) $(XC)/tools/weights_to_c $(XC)/gen/golden_weights.bin \
                $(XC)/gen/golden_bundle.bin $(foreach d,$(XC_DIRS),$(XC)/$(d)/core.list)

# The list scripts/cross_bench.sh reads: target opt mode short-run long-run, one line per measurement.
$(XC)/bench/manifest: mk/cross.mk
	@mkdir -p $(@D)
	$(Q)rm -f $@.tmp; $(foreach t,$(XC_TARGETS),$(foreach m,$(XC_BENCH_MODES),$(foreach o,$(call xc_bench_opts,$(m)),\
	  echo "$(t) $(o) $(m) $(XC_BENCH_K_$(m))" >> $@.tmp;))) mv $@.tmp $@
cross-bench: $(XC_BENCH_ELFS) $(XC)/bench/manifest $(XC)/m4-Os/core.list $(XC)/m4-Os/golden.elf

# The embedded suite (tests/test_embedded.c) is a host program, built with the other suites (make tests needs no
# cross compiler), that runs the firmware images under QEMU: it runs in each pass from here, after the images.
SUITES_ELSEWHERE += $(BUILD)/tests/test_embedded
run-embedded: cross-firmware $(BUILD)/tests/test_embedded
	$(Q)$(call run_suites,$(BUILD)/tests/test_embedded)
run-tests: run-embedded
bench: cross-bench

-include $(shell find $(XC) -name '*.d' 2>/dev/null)

# The perception images (issue #24): the golden stream of camera frames, and the bench of one frame's cost. They
# link with 64 KiB of RAM (firmware/cortexm_vision.ld; RISC-V: __ram_size) for the 160 x 120 frame and its work.
XC_VISION_LD_arm := -nostartfiles --specs=nano.specs -T firmware/cortexm_vision.ld -Wl,--gc-sections
XC_VISION_LD_rv := $(subst __ram_size=0x4000,__ram_size=0x10000,$(XC_LD_rv))
xc_vision_ld = $(if $(filter rv32,$(1)),$(XC_VISION_LD_rv),$(XC_VISION_LD_arm))
XC_VISION_K := 2 6
# The per-frame bench runs on the Cortex-M4 (the issue's target) only: each image traces some 10 M instructions.
XC_VISION_BENCH_TARGETS := m4
define XC_VISION_RULES
$(XC)/$(1)-$(2)/vision.elf: $$(call xc_objs,$(1),$(2),firmware/vision_main.c tests/support/golden_vision.c \
    firmware/fw_util.c $$(call xc_board,$(1))) $$(XC_CORE_OBJS_$(1)_$(2)) firmware/cortexm_vision.ld
	@$$(if $$(Q),echo "  XLD   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(call xc_vision_ld,$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ $$(filter %.o,$$^)
XC_VISION_ELFS += $(XC)/$(1)-$(2)/vision.elf
endef
$(foreach t,$(XC_TARGETS),$(foreach o,$(XC_OPTS),$(eval $(call XC_VISION_RULES,$(t),$(o)))))
define XC_VISION_BENCH_RULES
$(XC)/$(1)-$(2)/obj/bench-vision-$(3).o: firmware/vision_main.c
	@mkdir -p $$(@D)
	@$$(if $$(Q),echo "  XCC   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(XC_CFLAGS_FW) -DDP_BENCH_FRAMES=$(3) -c $$< -o $$@
$(XC)/$(1)-$(2)/bench-vision-$(3).elf: $(XC)/$(1)-$(2)/obj/bench-vision-$(3).o $$(call xc_objs,$(1),$(2),\
    tests/support/golden_vision.c firmware/fw_util.c $$(call xc_board,$(1))) $$(XC_CORE_OBJS_$(1)_$(2)) \
    firmware/cortexm_vision.ld
	@$$(if $$(Q),echo "  XLD   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(call xc_vision_ld,$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ $$(filter %.o,$$^)
XC_BENCH_ELFS += $(XC)/$(1)-$(2)/bench-vision-$(3).elf
endef
$(foreach t,$(XC_VISION_BENCH_TARGETS),$(foreach k,$(XC_VISION_K),$(eval $(call XC_VISION_BENCH_RULES,$(t),O2,$(k)))))
$(XC)/bench/manifest-vision: mk/cross.mk
	@mkdir -p $(@D)
	$(Q)rm -f $@.tmp; $(foreach t,$(XC_VISION_BENCH_TARGETS),echo "$(t) O2 vision $(XC_VISION_K)" >> $@.tmp;) mv $@.tmp $@
cross-firmware: $(XC_VISION_ELFS)
cross: $(XC_VISION_ELFS)
cross-bench: $(XC)/bench/manifest-vision
