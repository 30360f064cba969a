# Hardware in the loop (docs/embedded.md, "Hardware in the loop"): the board images that serve the controller over
# a UART, the core id both sides compare, the fault proxy, and the HIL tests (embedded group: they need QEMU).

# The core's build identity: a CRC of its sources and headers, compiled into the host's HIL client and each image.
DP_CORE_ID_FILES := $(sort $(foreach d,$(CORE_DIRS),$(shell find $(d) -name '*.[ch]')) \
  $(wildcard include/dacpaint/assert.h include/dacpaint/cereb.h include/dacpaint/context.h include/dacpaint/core_math.h include/dacpaint/crc32.h include/dacpaint/ctrl.h \
             include/dacpaint/fixed.h include/dacpaint/link.h include/dacpaint/reactive.h include/dacpaint/status.h))
DP_CORE_ID := $(shell cat $(DP_CORE_ID_FILES) | cksum | cut -d' ' -f1)u
$(BUILD)/obj/src/experiment/hil.o: HOST_CFLAGS += -DDP_CORE_ID=$(DP_CORE_ID)
$(BUILD)/obj/src/experiment/hil.o: $(DP_CORE_ID_FILES)

# Boards: target -> its UART and timer files. The M0 class keeps the default cerebellum within 8 KiB of RAM.
HIL_TARGETS := m0plus m4 rv32
HIL_BOARD_m0plus := firmware/hil_nrf51.c firmware/hil_cortexm.c firmware/fw_cortexm.c
HIL_BOARD_m4 := firmware/hil_cmsdk.c firmware/hil_cortexm.c firmware/fw_cortexm.c
HIL_BOARD_rv32 := firmware/hil_ns16550.c
HIL_DEFS_m0plus := -DDP_HIL_MAX_REPLICAS=16
HIL_LD_rv32 := --crt0=minimal -Wl,--gc-sections \
            -Wl,--defsym=__flash=0x80000000 -Wl,--defsym=__flash_size=0x40000 \
            -Wl,--defsym=__ram=0x80200000 -Wl,--defsym=__ram_size=0x4000 -Wl,--defsym=__stack_size=0x1000
hil_ld = $(if $(filter rv32,$(1)),$(HIL_LD_rv32),$(XC_LD_arm))
HIL_BAUD ?= 115200
HIL_LINK_SRCS := $(wildcard src/link/*.c)

define HIL_RULES
$(XC)/$(1)-$(2)/obj/firmware/hil_main.o: XC_CFLAGS_FW += -DDP_CORE_ID=$(DP_CORE_ID) $(HIL_DEFS_$(1))
$(XC)/$(1)-$(2)/obj/firmware/hil_main.o: $(DP_CORE_ID_FILES)
$(XC)/$(1)-$(2)/obj/firmware/hil_cmsdk.o $(XC)/$(1)-$(2)/obj/firmware/hil_nrf51.o: XC_CFLAGS_FW += -DDP_HIL_BAUD=$(HIL_BAUD)
$(XC)/$(1)-$(2)/hil.elf: $$(call xc_objs,$(1),$(2),firmware/hil_main.c $$(HIL_BOARD_$(1)) $$(HIL_LINK_SRCS)) \
    $$(XC_CORE_OBJS_$(1)_$(2)) \
    firmware/cortexm.ld
	@$$(if $$(Q),echo "  XLD   $$@")
	$$(Q)$$(call xc_cc,$(1)) $$(XC_ARCH_$(1)) -$(2) $$(call hil_ld,$(1)) -Wl,-Map=$$(@:.elf=.map) -o $$@ $$(filter %.o,$$^)
HIL_ELFS += $(XC)/$(1)-$(2)/hil.elf
endef
$(foreach t,$(HIL_TARGETS),$(foreach o,$(XC_OPTS),$(eval $(call HIL_RULES,$(t),$(o)))))

.PHONY: hil-firmware
hil-firmware: $(HIL_ELFS)

# The fault proxy, built for the host from the same link code as both ends.
$(XC)/host/obj/firmware/tools/hil_proxy.o: XC_HOST_CFLAGS += -D_POSIX_C_SOURCE=200809L
$(XC)/tools/hil_proxy: $(XC)/host/obj/firmware/tools/hil_proxy.o $(XC)/host/obj/src/link/link.o \
    $(XC)/host/obj/src/cereb/crc32.o $(XC)/host/obj/src/util/assert.o
	@mkdir -p $(@D)
	@$(if $(Q),echo "  LD    $@")
	$(Q)$(CC) -o $@ $^

# The link's objects on every cross target and level: no floating point, heap, stdio or division (as the core's).
HIL_LINK_XOBJS := $(foreach d,$(XC_DIRS),$(patsubst %.c,$(XC)/$(d)/obj/%.o,$(HIL_LINK_SRCS)))
.PHONY: hil-forbid
hil-forbid: $(HIL_LINK_XOBJS)
	$(Q)fail=0; for d in $(XC_DIRS); do sh scripts/cross_forbid.sh $${d%-*} $(patsubst %.c,$(XC)/$$d/obj/%.o,$(HIL_LINK_SRCS)) \
	  || fail=1; done; [ $$fail -eq 0 ] || { echo "hil: src/link failed the core's checks" >&2; exit 1; }

# The HIL tests (scripts/hil_test.sh): each board against the host run, then each fault through the proxy.
.PHONY: test-hil
test-hil: $(foreach t,$(HIL_TARGETS),$(XC)/$(t)-O2/hil.elf) $(XC)/tools/hil_proxy $(BUILD)/bin/paint_sim hil-forbid
	$(Q)BUILD=$(BUILD) XC=$(XC) sh scripts/test_suite.sh run $(DP_TEST_LOGS)/scripts hil sh scripts/hil_test.sh
test-all: test-hil
SCRIPT_CHECKS += hil

# The real-time table of docs/embedded.md (not part of make test: a few minutes under -icount).
.PHONY: hil-rt
hil-rt: $(HIL_ELFS) $(BUILD)/bin/paint_sim
	$(Q)BUILD=$(BUILD) XC=$(XC) sh scripts/hil_rt.sh
