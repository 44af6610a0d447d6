# boards.mk - firmware images for real boards, included by the Makefile.
#
#   make firmware BOARD=microbit     out/fw/microbit/fixray.{elf,hex,bin}
#   make size                        one line per board: flash and static RAM
#
# The same core and protocol sources as the simulated device; only the port
# folder and the -D limits differ. Images link no C library (-nostdlib): the
# shared mini_libc.c and libgcc's helpers (64-bit multiply and divide on the
# Cortex-M0) are all there is.
#
# A board is a folder of its own (UART, ticks, vectors, memory map) on an
# architecture folder (cortex-m/ or riscv/: start-up, irq.h, the shared output
# sections), with the shared main loop and receive ring of common/.

BOARDS      := microbit mps2-an385 mps2-an386 hifive1 pico
BOARD       ?= microbit
ARM_PREFIX  ?= arm-none-eabi-
ARM_CC      := $(ARM_PREFIX)gcc
ARM_OBJCOPY := $(ARM_PREFIX)objcopy
ARM_SIZE    := $(ARM_PREFIX)size
RV_PREFIX   ?= riscv64-unknown-elf-
FW          := $(OUT)/fw

FW_WARN    := -std=c99 -Wall -Wextra -pedantic -Werror
FW_OPT     := -Os -g -ffunction-sections -fdata-sections -fno-tree-loop-distribute-patterns
ARM_CFLAGS := $(FW_WARN) $(FW_OPT) -mthumb -I$(CURDIR)/firmware/ports/cortex-m
ARM_LDFLAGS := -nostdlib -nostartfiles -Wl,--gc-sections -Lfirmware/ports/cortex-m
# RV32IMAC as on the FE310; -ffreestanding because the compiler's own stdint.h
# is the freestanding one (no C library headers are used), no small-data
# section so nothing depends on gp
RV_CFLAGS  := $(FW_WARN) $(FW_OPT) -march=rv32imac_zicsr -mabi=ilp32 -ffreestanding \
              -msmall-data-limit=0 -I$(CURDIR)/firmware/ports/riscv \
              -isystem $(CURDIR)/firmware/ports/riscv/include
RV_LDFLAGS := -nostdlib -nostartfiles -Wl,--gc-sections -Lfirmware/ports/riscv

# per architecture: compiler, flags, the sources every board of it links
cortex-m_CC      := $(ARM_CC)
cortex-m_COMPILE := $(ARM_CFLAGS)
cortex-m_CFLAGS  := $(ARM_CFLAGS) $(ARM_LDFLAGS)
cortex-m_OBJCOPY := $(ARM_OBJCOPY)
cortex-m_SIZE    := $(ARM_SIZE)
riscv_CC         := $(RV_PREFIX)gcc
riscv_COMPILE    := $(RV_CFLAGS)
riscv_CFLAGS     := $(RV_CFLAGS) $(RV_LDFLAGS)
riscv_OBJCOPY    := $(RV_PREFIX)objcopy
riscv_SIZE       := $(RV_PREFIX)size
# libgcc as the Cortex-M boards link it; for RISC-V the rv32imac multilib's, named by path
# because gcc picks multilibs by the -march string and rv32imac_zicsr matches none
cortex-m_LIBGCC  := -lgcc
riscv_LIBGCC      = $(shell $(riscv_CC) -march=rv32imac -mabi=ilp32 -print-libgcc-file-name)
COMMON_PORT := $(wildcard firmware/ports/common/*.c)
cortex-m_SRC := $(wildcard firmware/ports/cortex-m/*.c) $(COMMON_PORT)
riscv_SRC    := $(wildcard firmware/ports/riscv/*.c firmware/ports/riscv/*.S) $(COMMON_PORT)
PORT_HEADERS := $(wildcard firmware/ports/*/*.h firmware/ports/*/*/*.h)

# the SysTick tick source, for the boards that link it (their _EXTRA)
SYSTICK := firmware/ports/cortex-m/systick/ticks.c

# board -> port folder, architecture, extra shared sources, CPU, limits. The micro:bit holds the bundled suite
# (32 spheres, width 320, 3 lights) in 8 KB of static RAM: a 112-byte receive
# buffer still takes the scene header with 3 lights and 3 spheres a frame (and
# a row mask of 792 rows), and a 32-byte ring suffices because the host waits
# for each answer; the transmit ring gets the 64 bytes the stack could spare
# (memory.ld). The MPS2 keeps the defaults.
microbit_PORT    := microbit
microbit_ARCH    := cortex-m
microbit_FLAGS   := -mcpu=cortex-m0 -DFR_MAX_SPHERES=32 -DFR_MAX_WIDTH=320 -DFR_MAX_LIGHTS=3 \
                    -DFR_RX_MAX=112 -DRX_RING_SIZE=32u -DTX_RING_SIZE=64u
mps2-an385_PORT  := mps2
mps2-an385_ARCH  := cortex-m
mps2-an385_EXTRA := $(SYSTICK)
mps2-an385_FLAGS := -mcpu=cortex-m3 -DMPS2_BOARD_NAME='"mps2-an385"'
mps2-an386_PORT  := mps2
mps2-an386_ARCH  := cortex-m
mps2-an386_EXTRA := $(SYSTICK)
mps2-an386_FLAGS := -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -DMPS2_BOARD_NAME='"mps2-an386"'
# Raspberry Pi Pico (RP2040, 264 KB SRAM): the default limits; its image starts with boot2
# (built and checksummed below) and is also written as UF2 for the Pico's boot drive
pico_PORT        := pico
pico_ARCH        := cortex-m
pico_EXTRA       := $(SYSTICK) $(FW)/pico-boot2/boot2.o
pico_FLAGS       := -mcpu=cortex-m0plus
# SiFive HiFive1 Rev B (FE310-G002: 16 KB data RAM): the micro:bit's limits, which hold
# the bundled suite, with the default receive buffer
hifive1_PORT     := hifive1
hifive1_ARCH     := riscv
hifive1_FLAGS    := -DFR_MAX_SPHERES=32 -DFR_MAX_WIDTH=320 -DFR_MAX_LIGHTS=3 -DRX_RING_SIZE=64u

# number profiles of any board image: make firmware BOARD=b PROFILE=f32|fx32-F (default
# fx64) -> out/fw/b-PROFILE/; the host opens them as qemu-b:PROFILE (fixray bench)
PROFILE ?=
PROFILE_FLAGS_ :=
PROFILE_FLAGS_f32 := -DFR_PROFILE=FR_NUM_F32 -fno-math-errno -Wdouble-promotion -Wfloat-conversion
PROFILE_FLAGS_fx32 = -DFR_PROFILE=FR_NUM_FX32 -DFR_FX32_FRAC=$(patsubst fx32-%,%,$(PROFILE))
PFLAGS = $(if $(filter fx32-%,$(PROFILE)),$(PROFILE_FLAGS_fx32),$(PROFILE_FLAGS_$(PROFILE)))
IMG := $(BOARD)$(if $(PROFILE),-$(PROFILE))

# Feature-reduced M3 images, what a board that never needs an effect would flash; only
# the performance measurements use them (tools/fixraydev/perf.py, docs/performance.md).
VARIANT_BOARDS := mps2-an385-flat mps2-an385-noshadows mps2-an385-nohighlights
$(foreach v,$(VARIANT_BOARDS),$(eval $(v)_ARCH := cortex-m)$(eval $(v)_EXTRA := $(SYSTICK)))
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

firmware: $(FW)/$(IMG)/fixray.elf $(FW)/$(IMG)/fixray.hex $(FW)/$(IMG)/fixray.bin \
          $(if $(filter pico,$(BOARD)),$(FW)/$(IMG)/fixray.uf2)

# the Pico's boot2: assembled on its own, padded to 252 bytes with the CRC-32 the boot ROM
# checks appended (tools/rp2040_image.py), and linked into the image's first 256 bytes
$(FW)/pico-boot2/boot2.o: firmware/ports/pico/boot2.S tools/rp2040_image.py
	@mkdir -p $(dir $@)
	$(ARM_CC) -mcpu=cortex-m0plus -mthumb -nostdlib -Wl,-Ttext=0x20041f00 -Wl,--entry=boot2_entry \
	  -o $(FW)/pico-boot2/boot2.elf $<
	$(ARM_OBJCOPY) -O binary $(FW)/pico-boot2/boot2.elf $(FW)/pico-boot2/boot2-code.bin
	$(PYTHON) tools/rp2040_image.py boot2 $(FW)/pico-boot2/boot2-code.bin $(FW)/pico-boot2/boot2.bin
	cd $(FW)/pico-boot2 && $(ARM_OBJCOPY) -I binary -O elf32-littlearm -B arm \
	  --rename-section .data=.boot2,alloc,load,readonly,contents boot2.bin boot2.o

$(FW)/%/fixray.uf2: $(FW)/%/fixray.bin tools/rp2040_image.py
	$(PYTHON) tools/rp2040_image.py uf2 $< $@

# rp2040js for tools/rp2040js/pico.mjs, at the version its lock file pins. RP2040JS is
# where the harness runs with its node_modules: the checkout's tools/rp2040js, or (an
# installed fixray, whose package folder may be read-only) a copy under its cache
.PHONY: rp2040js
RP2040JS_SRC := tools/rp2040js
RP2040JS     ?= $(RP2040JS_SRC)
RP2040JS_FILES := package.json package-lock.json pico.mjs
rp2040js: $(RP2040JS)/node_modules/rp2040js/package.json $(RP2040JS)/pico.mjs
ifneq ($(RP2040JS),$(RP2040JS_SRC))
$(addprefix $(RP2040JS)/,$(RP2040JS_FILES)): $(RP2040JS)/%: $(RP2040JS_SRC)/%
	@mkdir -p $(dir $@)
	cp $< $@
endif
$(RP2040JS)/node_modules/rp2040js/package.json: $(RP2040JS)/package-lock.json $(RP2040JS)/package.json
	cd $(RP2040JS) && npm ci --no-audit --no-fund --loglevel=error
	@touch $@

firmware-all: $(foreach b,$(BOARDS),$(FW)/$(b)/fixray.elf $(FW)/$(b)/fixray.hex $(FW)/$(b)/fixray.bin)

# one rule per board (and per board and profile), so make knows each image's own sources;
# $(1) is the board, $(2) the output folder, $(3) extra flags
define board_rules
$(FW)/$(2)/fixray.elf: $(CORE) $(PROTO) $(HEADERS) $($($(1)_ARCH)_SRC) $($(1)_EXTRA) $(PORT_HEADERS) \
                       $(wildcard firmware/ports/$($(1)_PORT)/*) \
                       $(wildcard firmware/ports/$($(1)_ARCH)/*.ld) firmware/ports/boards.mk
	@mkdir -p $$(dir $$@)
	$($($(1)_ARCH)_CC) $($($(1)_ARCH)_CFLAGS) $($(1)_FLAGS) $(3) \
	  -T firmware/ports/$($(1)_PORT)/memory.ld -Wl,-Map=$(FW)/$(2)/fixray.map \
	  -o $$@ $(wildcard firmware/ports/$($(1)_PORT)/*.c) $($(1)_EXTRA) $($($(1)_ARCH)_SRC) $(PROTO) $(CORE) \
	  $$($($(1)_ARCH)_LIBGCC)
$(FW)/$(2)/fixray.hex: $(FW)/$(2)/fixray.elf
	$($($(1)_ARCH)_OBJCOPY) -O ihex $$< $$@
$(FW)/$(2)/fixray.bin: $(FW)/$(2)/fixray.elf
	$($($(1)_ARCH)_OBJCOPY) -O binary $$< $$@

$(FW)/$(2)/stack.json: $(FW)/$(2)/fixray.elf tools/stack_depth.py firmware/core/fr_fixed.c
	@rm -rf $(FW)/$(2)/callgraph && mkdir -p $(FW)/$(2)/callgraph
	cd $(FW)/$(2)/callgraph && for f in $(filter %.c,$(wildcard firmware/ports/$($(1)_PORT)/*.c) $($(1)_EXTRA) $($($(1)_ARCH)_SRC) $(PROTO) $(CORE)); do \
	  $($($(1)_ARCH)_CC) $($($(1)_ARCH)_COMPILE) $($(1)_FLAGS) $(3) -fcallgraph-info=su -c -o $$$$(basename $$$$f .c).o $(CURDIR)/$$$$f || exit 1; done
	$(PYTHON) tools/stack_depth.py $(FW)/$(2)/callgraph --isr $($(1)_ISRS) --indirect $(STACK_INDIRECT) \
	  --asm firmware/core/fr_fixed.c --json > $$@
endef
$(foreach b,$(BOARDS) $(VARIANT_BOARDS),$(eval $(call board_rules,$(b),$(b),)))

ifneq ($(PROFILE),)
$(eval $(call board_rules,$(BOARD),$(IMG),$(PFLAGS)))
endif

# fr_fixed.h's ARMv6-M assembly against its C form, on a Cortex-M0 under QEMU
# (tests/c/thumb1_tests.c, run by tests/test_boards.py): the boards' crt0 and
# memory map, semihosting for the result line
.PHONY: thumb1-arith
thumb1-arith: $(FW)/thumb1/thumb1_tests.elf
$(FW)/thumb1/thumb1_tests.elf: tests/c/thumb1_tests.c tests/c/on_target.h firmware/ports/cortex-m/crt0.c firmware/core/fr_fixed.c $(HEADERS) \
                               firmware/ports/microbit/memory.ld firmware/ports/cortex-m/sections.ld
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CFLAGS) $(ARM_LDFLAGS) -mcpu=cortex-m0 -T firmware/ports/microbit/memory.ld \
	  -o $@ tests/c/thumb1_tests.c firmware/ports/cortex-m/crt0.c firmware/core/fr_fixed.c -lgcc

# flash = what is programmed (.text + .data's initial values); static RAM =
# .data + .bss + the reserved stack, i.e. everything but the heap (there is none)
# boards whose compiler is here (a missing one is said, not an error: `make size` is a report)
HAVE_CC = $(if $(shell command -v $($($(1)_ARCH)_CC)),$(1))
SIZE_BOARDS := $(foreach b,$(BOARDS),$(call HAVE_CC,$(b)))
size: $(foreach b,$(SIZE_BOARDS),$(FW)/$(b)/fixray.elf)
	@$(foreach b,$(filter-out $(SIZE_BOARDS),$(BOARDS)),echo "$(b) skipped: $($($(b)_ARCH)_CC) not found";)
	@$(foreach b,$(SIZE_BOARDS),$($($(b)_ARCH)_SIZE) -A $(FW)/$(b)/fixray.elf | awk -v b=$(b) \
	    '$$1==".boot2"{r=$$2} $$1==".text"{t=$$2} $$1==".data"{d=$$2} $$1==".bss"{s=$$2} \
	     $$1==".stack"{k=$$2} END{printf "%s flash=%d ram=%d\n", b, t+d+r, d+s+k}';)

# --- the board tier: every bundled scene under QEMU, bit-identical to the sim ----------
.PHONY: test-boards boards-report

# FIXRAY_REQUIRE_BOARDS=1 (CI) turns a missing toolchain or QEMU into a failure
test-boards: venv sim
	$(PY) -m pytest -q tests/test_boards.py tests/test_determinism.py

# FIXRAY_REQUIRE_PICO=1 (CI) turns a missing Node, npm or ARM toolchain into a failure
.PHONY: test-pico
test-pico: venv sim
	$(PY) -m pytest -q tests/test_pico.py

boards-report: venv firmware-all
	$(PY) tools/boards_report.py
