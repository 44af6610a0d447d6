# build.mk - the device builds: the simulated device (sim and its variants), the board
# images (ports/boards.mk) and the Uno's (ports/uno/uno.mk). The repository's Makefile
# includes it; an installed fixray ships this tree as package data and runs
#   make -C <package>/_firmware -f firmware/build.mk OUT=<cache> PYTHON=<python> TARGET
# so a board or the simulator builds from the same rules in and out of the checkout
# (host/fixray/devices/build.py). Paths are relative to the tree that holds firmware/.

SHELL   := /bin/bash
PYTHON  ?= python3
OUT     ?= out

CC      ?= cc
CSTD    := -std=c99 -Wall -Wextra -pedantic -Werror
CFLAGS  ?= -O2
CORE    := $(wildcard firmware/core/*.c)
PROTO   := $(wildcard firmware/proto/*.c)
HEADERS := $(wildcard firmware/core/*.h firmware/proto/*.h)
POSIX   := firmware/ports/posix/main.c
SAN     := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g

.PHONY: sim sim-variants

# --- simulated device: the firmware's own C on this machine ------------------------------
sim: $(OUT)/sim/fixray-sim

$(OUT)/sim/fixray-sim: $(CORE) $(PROTO) $(POSIX) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) $(CFLAGS) -o $@ $(POSIX) $(PROTO) $(CORE) -pthread

# Variants of the simulated device (--device sim:NAME): sanitizers, culling off, and
# builds with features compiled out, as a tiny board would be built.
SIM_FLAGS_asan         := -O1 $(SAN)
SIM_FLAGS_nocull       := $(CFLAGS) -DFR_NO_CULLING -DFR_BG_RUNS=0 -DFR_FLAT_NO_ROOT=0   # every shortcut off: segment tests and roots everywhere
SIM_FLAGS_flat         := $(CFLAGS) -DFR_FEATURE_DIFFUSE=0 -DFR_FEATURE_SHADOWS=0 -DFR_FEATURE_HIGHLIGHTS=0
SIM_FLAGS_noshadows    := $(CFLAGS) -DFR_FEATURE_SHADOWS=0
SIM_FLAGS_nohighlights := $(CFLAGS) -DFR_FEATURE_HIGHLIGHTS=0
SIM_FLAGS_onelight     := $(CFLAGS) -DFR_FEATURE_MULTILIGHT=0
# number profiles (docs/numerics.md, "Profiles"): f32, and fx32 at several fraction widths
FLOAT_WARN             := -Wdouble-promotion -Wfloat-conversion
SIM_FLAGS_f32          := $(CFLAGS) -DFR_PROFILE=FR_NUM_F32 -fno-math-errno $(FLOAT_WARN)
SIM_FLAGS_f32-softsqrt := $(CFLAGS) -DFR_PROFILE=FR_NUM_F32 $(FLOAT_WARN)
FX32_FRACS             := 8 10 12 14
$(foreach f,$(FX32_FRACS),$(eval SIM_FLAGS_fx32-$(f) := $(CFLAGS) -DFR_PROFILE=FR_NUM_FX32 -DFR_FX32_FRAC=$(f)))
# the Uno's limits and profile (firmware/ports/uno/uno.mk), so HELLO matches simavr-uno's
SIM_FLAGS_uno           = $(CFLAGS) $(UNO_LIMITS) $(UNO_PROFILE_FLAGS)
# and at fx64 whatever UNO_PROFILE is, beside it: simavr-uno:fx64's twin (tools/uno_report.py)
SIM_FLAGS_uno-fx64      = $(CFLAGS) $(UNO_LIMITS)
SIM_VARIANTS := $(patsubst SIM_FLAGS_%,%,$(filter SIM_FLAGS_%,$(.VARIABLES)))

$(OUT)/sim/fixray-sim-%: $(CORE) $(PROTO) $(POSIX) $(HEADERS)
	@test -n "$(SIM_FLAGS_$*)" || { echo "unknown sim variant '$*' (known: $(SIM_VARIANTS))"; exit 1; }
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) $(SIM_FLAGS_$*) -o $@ $(POSIX) $(PROTO) $(CORE) -pthread

# the variant names, one a line: what `--device sim:VARIANT` accepts (devices/registry.py)
sim-variants:
	@printf '%s\n' $(SIM_VARIANTS)

include firmware/ports/boards.mk
include firmware/ports/uno/uno.mk
