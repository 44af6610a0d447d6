# boards.mk - firmware images for real boards, included by the Makefile.
#
#   make firmware BOARD=microbit     out/fw/microbit/fixray.{elf,hex,bin}
#   make size                        one line per board: flash and static RAM
#
# The same core and protocol sources as the simulated device; only the port
# folder and the -D limits differ. Images link no C library (-nostdlib): the
# port's mini_libc.c and libgcc's helpers (64-bit multiply and divide on the
# Cortex-M0) are all there is.

BOARDS      := microbit mps2-an385 mps2-an386
BOARD       ?= microbit
ARM_PREFIX  ?= arm-none-eabi-
ARM_CC      := $(ARM_PREFIX)gcc
ARM_OBJCOPY := $(ARM_PREFIX)objcopy
ARM_SIZE    := $(ARM_PREFIX)size
FW          := $(OUT)/fw

ARM_CFLAGS := -std=c99 -Wall -Wextra -pedantic -Werror -Os -g -mthumb \
              -ffunction-sections -fdata-sections -fno-tree-loop-distribute-patterns
ARM_LDFLAGS := -nostdlib -nostartfiles -Wl,--gc-sections -Lfirmware/ports/cortex-m

CORTEXM := $(wildcard firmware/ports/cortex-m/*.c)
PORT_HEADERS := $(wildcard firmware/ports/*/*.h)

# board -> port folder, CPU, limits. The micro:bit holds the bundled suite
# (32 spheres, width 320, 3 lights) in 8 KB of static RAM: a 112-byte receive
# buffer still takes the scene header with 3 lights and 3 spheres a frame (and
# a row mask of 792 rows), and a 32-byte ring suffices because the host waits
# for each answer. The MPS2 keeps the defaults.
microbit_PORT    := microbit
microbit_FLAGS   := -mcpu=cortex-m0 -DFR_MAX_SPHERES=32 -DFR_MAX_WIDTH=320 -DFR_MAX_LIGHTS=3 \
                    -DFR_RX_MAX=112 -DRX_RING_SIZE=32u
mps2-an385_PORT  := mps2
mps2-an385_FLAGS := -mcpu=cortex-m3 -DMPS2_BOARD_NAME='"mps2-an385"'
mps2-an386_PORT  := mps2
mps2-an386_FLAGS := -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -DMPS2_BOARD_NAME='"mps2-an386"'

# number profiles of any board image: make firmware BOARD=b PROFILE=f32|fx32-F (default
# fx64) -> out/fw/b-PROFILE/; the host opens them as qemu-b:PROFILE (fixray bench)
PROFILE ?=
PROFILE_FLAGS_ :=
PROFILE_FLAGS_f32 := -DFR_PROFILE=FR_NUM_F32 -fno-math-errno -Wdouble-promotion -Wfloat-conversion
PROFILE_FLAGS_fx32 = -DFR_PROFILE=FR_NUM_FX32 -DFR_FX32_FRAC=$(patsubst fx32-%,%,$(PROFILE))
PFLAGS = $(if $(filter fx32-%,$(PROFILE)),$(PROFILE_FLAGS_fx32),$(PROFILE_FLAGS_$(PROFILE)))
IMG := $(BOARD)$(if $(PROFILE),-$(PROFILE))

# Feature-reduced M3 images, what a board that never needs an effect would flash; only
# the performance measurements use them (fixray.perf, docs/performance.md).
VARIANT_BOARDS := mps2-an385-flat mps2-an385-noshadows mps2-an385-nohighlights
mps2-an385-flat_PORT         := mps2
mps2-an385-flat_FLAGS        := $(mps2-an385_FLAGS) -DFR_FEATURE_DIFFUSE=0 -DFR_FEATURE_SHADOWS=0 -DFR_FEATURE_HIGHLIGHTS=0
mps2-an385-noshadows_PORT    := mps2
mps2-an385-noshadows_FLAGS   := $(mps2-an385_FLAGS) -DFR_FEATURE_SHADOWS=0
mps2-an385-nohighlights_PORT := mps2
mps2-an385-nohighlights_FLAGS := $(mps2-an385_FLAGS) -DFR_FEATURE_HIGHLIGHTS=0

.PHONY: firmware firmware-all size stack

# The deepest stack an image can use, computed from gcc's call graph of the same sources
# and flags (-fcallgraph-info=su, tools/stack_depth.py): out/fw/BOARD/stack.json. The
# interrupt handlers can arrive at the deepest point; the fr_port callbacks are what
# fr_device.c calls through pointers. tests/test_boards.py checks it fits the reserved
# stack (memory.ld's STACK_SIZE).
STACK_INDIRECT := port_getc,port_write,port_ticks
microbit_ISRS   := uart0_irq
mps2-an385_ISRS := uart0_rx_irq,systick_irq
mps2-an386_ISRS := uart0_rx_irq,systick_irq
stack: $(FW)/$(BOARD)/stack.json

firmware: $(FW)/$(IMG)/fixray.elf $(FW)/$(IMG)/fixray.hex $(FW)/$(IMG)/fixray.bin

firmware-all: $(foreach b,$(BOARDS),$(FW)/$(b)/fixray.elf $(FW)/$(b)/fixray.hex $(FW)/$(b)/fixray.bin)

# one rule per board, so make knows each image's own sources
define board_rules
$(FW)/$(1)/fixray.elf: $(CORE) $(PROTO) $(HEADERS) $(CORTEXM) $(PORT_HEADERS) \
                       $(wildcard firmware/ports/$($(1)_PORT)/*) firmware/ports/cortex-m/sections.ld \
                       firmware/ports/boards.mk
	@mkdir -p $$(dir $$@)
	$(ARM_CC) $(ARM_CFLAGS) $($(1)_FLAGS) $(ARM_LDFLAGS) \
	  -T firmware/ports/$($(1)_PORT)/memory.ld -Wl,-Map=$(FW)/$(1)/fixray.map \
	  -o $$@ $(wildcard firmware/ports/$($(1)_PORT)/*.c) $(CORTEXM) $(PROTO) $(CORE) -lgcc

$(FW)/$(1)/stack.json: $(FW)/$(1)/fixray.elf tools/stack_depth.py
	@rm -rf $(FW)/$(1)/callgraph && mkdir -p $(FW)/$(1)/callgraph
	cd $(FW)/$(1)/callgraph && for f in $(wildcard firmware/ports/$($(1)_PORT)/*.c) $(CORTEXM) $(PROTO) $(CORE); do \
	  $(ARM_CC) $(ARM_CFLAGS) $($(1)_FLAGS) -fcallgraph-info=su -c -o $$$$(basename $$$$f .c).o $(CURDIR)/$$$$f || exit 1; done
	$(PYTHON) tools/stack_depth.py $(FW)/$(1)/callgraph --isr $($(1)_ISRS) --indirect $(STACK_INDIRECT) --json > $$@
endef
$(foreach b,$(BOARDS) $(VARIANT_BOARDS),$(eval $(call board_rules,$(b))))

ifneq ($(PROFILE),)
$(FW)/$(BOARD)-$(PROFILE)/fixray.elf: $(CORE) $(PROTO) $(HEADERS) $(CORTEXM) $(PORT_HEADERS) \
                                     firmware/ports/boards.mk
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CFLAGS) $($(BOARD)_FLAGS) $(PFLAGS) $(ARM_LDFLAGS) \
	  -T firmware/ports/$($(BOARD)_PORT)/memory.ld -Wl,-Map=$(FW)/$(IMG)/fixray.map \
	  -o $@ $(wildcard firmware/ports/$($(BOARD)_PORT)/*.c) $(CORTEXM) $(PROTO) $(CORE) -lgcc
endif

$(FW)/%/fixray.hex: $(FW)/%/fixray.elf
	$(ARM_OBJCOPY) -O ihex $< $@

$(FW)/%/fixray.bin: $(FW)/%/fixray.elf
	$(ARM_OBJCOPY) -O binary $< $@

# flash = what is programmed (.text + .data's initial values); static RAM =
# .data + .bss + the reserved stack, i.e. everything but the heap (there is none)
size: $(foreach b,$(BOARDS),$(FW)/$(b)/fixray.elf)
	@for b in $(BOARDS); do \
	  $(ARM_SIZE) -A $(FW)/$$b/fixray.elf | awk -v b=$$b \
	    '$$1==".text"{t=$$2} $$1==".data"{d=$$2} $$1==".bss"{s=$$2} $$1==".stack"{k=$$2} \
	     END{printf "%s flash=%d ram=%d\n", b, t+d, d+s+k}'; \
	done

# --- the board tier: every bundled scene under QEMU, bit-identical to the sim ----------
.PHONY: test-boards boards-report

# FIXRAY_REQUIRE_BOARDS=1 (CI) turns a missing toolchain or QEMU into a failure
test-boards: venv sim
	$(PY) -m pytest -q tests/test_boards.py

boards-report: venv firmware-all
	$(PY) tools/boards_report.py
