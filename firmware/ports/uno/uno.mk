# uno.mk - the Arduino Uno (ATmega328P, 16 MHz, 2 KB RAM, 32 KB flash) and its
# simulated twin under simavr. Included by the Makefile.
#
#   make firmware BOARD=uno [UNO_PROFILE=fx32-12] [UNO_BAUD=115200]
#                          out/fw/uno/fixray.{elf,hex,bin}: the image avrdude flashes
#   make simavr-uno        out/tools/simavr-uno: the harness that runs that ELF
#   make test-uno          the uno tier (tests/test_uno.py) under simavr
#   make uno-report        re-measures the README's Uno figures (tools/uno_report.py)

#
# Built with Debian's gcc-avr and avr-libc (its start-up code and ISR
# vectors; the core and protocol use only memcpy/memset/memcmp/strlen).

AVR_CC      ?= avr-gcc
AVR_OBJCOPY ?= avr-objcopy
AVR_SIZE    ?= avr-size
UNO_MCU     := atmega328p
UNO_F_CPU   := 16000000UL
UNO_BAUD    ?= 115200
UNO_DIR     := firmware/ports/uno

# The limits the Uno announces in HELLO: the tier's scene (64x64, four spheres,
# one light, so multilight is compiled out). A 52-byte receive buffer (rx_max 51)
# takes the 51-byte SCENE_HEADER with its one light, one 41-byte SCENE_SPHERES
# frame at a time (the host chunks to it) and a RENDER with a mask of 39 bytes
# (312 rows: the whole of any 64-row image). A flat pixel takes its root as a lit
# one does (FR_FLAT_NO_ROOT=0): fx32's second copy of the classification does not fit.
UNO_LIMITS := -DFR_MAX_SPHERES=4 -DFR_MAX_LIGHTS=1 -DFR_FEATURE_MULTILIGHT=0 -DFR_MAX_WIDTH=64 -DFR_RX_MAX=52 -DFR_BG_RUNS=0 -DFR_FLAT_NO_ROOT=0

# --- precision profile ---------------------------------------------------------------
# UNO_PROFILE picks the core's number formats for both the image and sim:uno, so the two
# stay bit-identical: fx64, f32 or fx32-F (docs/numerics.md, "Profiles"). fx64 fits the
# flash and 2 KB with little to spare and renders more slowly (README's Uno block,
# simavr-uno:fx64), so the Uno defaults to fx32.
UNO_PROFILE ?= fx32-12
UNO_PROFILE_FLAGS = $(if $(filter fx32-%,$(UNO_PROFILE)),-DFR_PROFILE=FR_NUM_FX32 -DFR_FX32_FRAC=$(patsubst fx32-%,%,$(UNO_PROFILE)),$(if $(filter f32,$(UNO_PROFILE)),-DFR_PROFILE=FR_NUM_F32,))

# avr-gcc's 16-bit int promotes uint16_t to unsigned int, so the core's
# `int i < s->nspheres` loops warn under -Wextra (harmless: both sides are
# 0..4096). -Wno-sign-compare on this target only, until the core casts.
UNO_WAIVERS := -Wno-sign-compare
# Optimisation: flash comes first (32 KB less the 512-byte Optiboot bootloader). Every
# profile builds small: -Os with shared prologues, no inlining beyond what the code forces
# (FR_ALWAYS_INLINE) and no loop rewriting. fx64's 64- and 128-bit arithmetic is
# over the limit even so; fx32's row state (more code, fewer cycles) is over it even
# at plain -Os. UNO_OPT_HOT compiles UNO_HOT_SRC with other flags, to try a faster hot
# path within the budget: `make uno-report` measures flash and cycles (README), and
# tools/uno_profile.py says where the cycles go (their history is in the commit log).
# -mstrict-X (X only as a post-increment pointer) saves 600 bytes and a little time. The hot
# files keep gcc's loop optimisations, which cost 200 bytes there and save 3% of uno4's cycles;
# -O2 there saves nothing more, -mno-call-prologues 3% for 1.5 KB the flash does not have.
UNO_OPT_SMALL := -Os -mcall-prologues -mrelax -fno-inline -fno-move-loop-invariants \
                 -fno-tree-loop-optimize -mstrict-X
UNO_OPT ?= $(UNO_OPT_SMALL) -ffunction-sections -fdata-sections
# fx64 has no room for them: its hot files stay at UNO_OPT_SMALL.
UNO_OPT_HOT ?= $(if $(filter fx64,$(UNO_PROFILE)),,-ftree-loop-optimize -fmove-loop-invariants)
UNO_HOT_SRC := firmware/core/fr_render.c firmware/core/fr_cull.c
# fx64's row state and wide frames need the RAM more than a line needs the ring: a 32-byte
# ring holds less than a line, so uno_uart_write waits for the rest (outside DONE's render
# ticks), where 128 bytes let fx32 render the next row meanwhile
UNO_TX_RING ?= $(if $(filter fx64,$(UNO_PROFILE)),32,128)
UNO_CFLAGS = -std=c99 -Wall -Wextra -pedantic -Werror $(UNO_WAIVERS) -g \
             -mmcu=$(UNO_MCU) -DF_CPU=$(UNO_F_CPU) -DUNO_BAUD=$(UNO_BAUD)UL -DUNO_TX_RING=$(UNO_TX_RING)u \
             $(UNO_OPT) $(UNO_LIMITS) $(UNO_PROFILE_FLAGS) -include $(UNO_DIR)/uno_rom.h
UNO_LDFLAGS := -mmcu=$(UNO_MCU) -Wl,--gc-sections -Wl,--relax

UNO_FW    := $(FW)/uno
# a stamp that changes only when the flags do, so UNO_PROFILE=... or UNO_BAUD=...
# rebuilds the image and sim:uno instead of reusing a stale one
UNO_STAMP := $(UNO_FW)/build-flags
UNO_FLAGS_NOW = $(UNO_CFLAGS) hot: $(UNO_OPT_HOT)
$(shell mkdir -p $(UNO_FW) && { test "$$(cat $(UNO_STAMP) 2>/dev/null)" = "$(strip $(UNO_FLAGS_NOW))" || echo "$(strip $(UNO_FLAGS_NOW))" > $(UNO_STAMP); })

$(UNO_FW)/fixray.elf: $(CORE) $(PROTO) $(HEADERS) $(wildcard $(UNO_DIR)/*.c $(UNO_DIR)/*.h) \
                      $(UNO_DIR)/uno.mk $(UNO_STAMP)
	@mkdir -p $(dir $@)
	$(foreach f,$(UNO_HOT_SRC),$(AVR_CC) $(UNO_CFLAGS) $(UNO_OPT_HOT) -c -o $(UNO_FW)/hot-$(notdir $(f:.c=.o)) $(f) &&) true
	$(AVR_CC) $(UNO_CFLAGS) $(UNO_LDFLAGS) -Wl,-Map=$(UNO_FW)/fixray.map -o $@ \
	  $(wildcard $(UNO_DIR)/*.c) $(PROTO) $(filter-out $(UNO_HOT_SRC),$(CORE)) \
	  $(foreach f,$(UNO_HOT_SRC),$(UNO_FW)/hot-$(notdir $(f:.c=.o)))

# fr_fixed.h's AVR-only arithmetic checked on the chip (tests/test_uno.py runs it under the
# harness): the image's flags, so the code under test is what the firmware gets, but at
# fx64 whatever UNO_PROFILE is (fr_fixed.c is the same in every profile; fx64's kernel
# has assembly of its own to check, fk_seg_misses), and with FR_AVR_REF: the C of each
# routine that has assembly, to compare with
.PHONY: uno-arith
uno-arith: $(UNO_FW)/avr-arith.elf
$(UNO_FW)/avr-arith.elf: tests/c/avr_arith_tests.c tests/c/on_target.h $(HEADERS) firmware/core/fr_fixed.c $(UNO_DIR)/uno.mk $(UNO_STAMP)
	@mkdir -p $(dir $@)
	$(AVR_CC) $(filter-out $(UNO_PROFILE_FLAGS),$(UNO_CFLAGS)) -DFR_AVR_REF $(UNO_LDFLAGS) -o $@ $< firmware/core/fr_fixed.c

# explicit rules: they take precedence over boards.mk's ARM pattern rules
$(UNO_FW)/fixray.hex: $(UNO_FW)/fixray.elf
	$(AVR_OBJCOPY) -O ihex -R .eeprom $< $@

$(UNO_FW)/fixray.bin: $(UNO_FW)/fixray.elf
	$(AVR_OBJCOPY) -O binary -R .eeprom $< $@

# --- the simulated Uno: simavr running that ELF -------------------------------------
SIMAVR_UNO := $(OUT)/tools/simavr-uno
.PHONY: simavr-uno test-uno size-uno flash-uno uno-report

simavr-uno: $(SIMAVR_UNO) $(UNO_FW)/fixray.elf

# simavr's headers include each other by bare name and are not -pedantic clean:
# -isystem keeps our warnings on our code
$(SIMAVR_UNO): tools/simavr_uno.c
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O2 -isystem /usr/include/simavr -o $@ $< -lsimavr

# sim:uno (Makefile SIM_FLAGS_uno) is the host build with the Uno's limits and
# profile; it must be rebuilt when they change
$(OUT)/sim/fixray-sim-uno: $(UNO_STAMP)

# without the AVR tools the tests skip (or, under FIXRAY_REQUIRE_AVR=1, fail) and say
# why, so nothing AVR is built here: the tests build what they use through make
test-uno: venv sim
	UNO_PROFILE=$(UNO_PROFILE) $(PY) -m pytest -q tests/test_uno.py

uno-report: venv sim
	UNO_PROFILE=$(UNO_PROFILE) $(PY) tools/uno_report.py

# flash = .text + .data's initial values; RAM = .data + .bss (the stack is
# measured under simavr: tests/test_uno.py, README)
size-uno: $(UNO_FW)/fixray.elf
	@$(AVR_SIZE) -A $< | awk '$$1==".text"{t=$$2} $$1==".data"{d=$$2} $$1==".bss"{s=$$2} \
	  END{printf "uno flash=%d ram=%d\n", t+d, d+s}'

# a real Uno through its Optiboot bootloader (UNO_PORT: its serial port)
UNO_PORT ?= /dev/ttyACM0
flash-uno: $(UNO_FW)/fixray.hex
	avrdude -p m328p -c arduino -P $(UNO_PORT) -b 115200 -D -U flash:w:$<:i

# `make size` lists the Uno too where avr-gcc is installed, and says why not where not
ifneq ($(shell command -v $(AVR_CC) 2>/dev/null),)
size: size-uno
else
size: size-uno-missing
.PHONY: size-uno-missing
size-uno-missing:
	@echo "uno: not built ($(AVR_CC) not found; Debian: gcc-avr avr-libc)"
endif
