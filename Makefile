# fixray - the two commands that matter: `make demo` and `make test`.
# Everything generated goes to out/ (ignored by git).

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
FIXRAY := $(VENV)/bin/fixray
OUT    := out

CC      ?= cc
CSTD    := -std=c99 -Wall -Wextra -pedantic -Werror
CFLAGS  ?= -O2
CORE    := $(wildcard firmware/core/*.c)
PROTO   := $(wildcard firmware/proto/*.c)
HEADERS := $(wildcard firmware/core/*.h firmware/proto/*.h)
POSIX   := firmware/ports/posix/main.c
SAN     := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g

.PHONY: all demo test test-c test-py test-usb sanitize sim venv clean help

all: sim venv

help:
	@echo "make demo      render the demo scene on the simulated device -> out/demo.png"
	@echo "make test      every test (C unit tests, vectors, end-to-end, properties)"
	@echo "make sanitize  C tests and end-to-end renders under ASan + UBSan"
	@echo "make sim       build the simulated device (out/sim/fixray-sim)"
	@echo "make test-usb  the device suite again, through the simulated USB device (usb-sim)"
	@echo "make firmware BOARD=microbit|mps2-an385|mps2-an386   board image (.elf .hex .bin)"
	@echo "make size      flash and static RAM per board"
	@echo "make test-boards  the board images under QEMU against the simulated device"
	@echo "make boards-report  re-measure the README's per-board figures"
	@echo "make firmware BOARD=uno [PROFILE=fx64]   Arduino Uno image; make test-uno runs it under simavr"

# --- host tool ---------------------------------------------------------------------------
$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $@

venv: $(VENV)/.installed

# --- simulated device: the firmware's own C on this machine ------------------------------
sim: $(OUT)/sim/fixray-sim

$(OUT)/sim/fixray-sim: $(CORE) $(PROTO) $(POSIX) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) $(CFLAGS) -o $@ $(POSIX) $(PROTO) $(CORE)

# Variants of the simulated device (--device sim:NAME): sanitizers, culling off, and
# builds with features compiled out, as a tiny board would be built.
SIM_FLAGS_asan         := -O1 $(SAN)
SIM_FLAGS_nocull       := $(CFLAGS) -DFR_NO_CULLING
SIM_FLAGS_flat         := $(CFLAGS) -DFR_FEATURE_DIFFUSE=0 -DFR_FEATURE_SHADOWS=0 -DFR_FEATURE_HIGHLIGHTS=0
SIM_FLAGS_noshadows    := $(CFLAGS) -DFR_FEATURE_SHADOWS=0
SIM_FLAGS_nohighlights := $(CFLAGS) -DFR_FEATURE_HIGHLIGHTS=0
SIM_FLAGS_onelight     := $(CFLAGS) -DFR_FEATURE_MULTILIGHT=0
# the Uno's limits and profile (firmware/ports/uno/uno.mk), so HELLO matches simavr-uno's
SIM_FLAGS_uno           = $(CFLAGS) $(UNO_LIMITS) $(UNO_PROFILE_FLAGS)
SIM_VARIANTS := $(patsubst SIM_FLAGS_%,%,$(filter SIM_FLAGS_%,$(.VARIABLES)))

$(OUT)/sim/fixray-sim-%: $(CORE) $(PROTO) $(POSIX) $(HEADERS)
	@test -n "$(SIM_FLAGS_$*)" || { echo "unknown sim variant '$*' (known: $(SIM_VARIANTS))"; exit 1; }
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) $(SIM_FLAGS_$*) -o $@ $(POSIX) $(PROTO) $(CORE)

# --- C unit tests ------------------------------------------------------------------------
$(OUT)/test/core_tests: tests/c/core_tests.c $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 -g -o $@ tests/c/core_tests.c $(PROTO) $(CORE) -lm

$(OUT)/test/core_tests-asan: tests/c/core_tests.c $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(SAN) -o $@ tests/c/core_tests.c $(PROTO) $(CORE) -lm

test-c: $(OUT)/test/core_tests
	$(OUT)/test/core_tests tests/vectors

test-py: venv sim
	$(PY) -m pytest -q --ignore=tests/test_boards.py --ignore=tests/test_uno.py

test: test-c test-py test-usb sanitize test-boards test-uno

# the same device tests with every byte crossing pyusb's core and the simulated USB device
test-usb: venv sim
	FIXRAY_TEST_DEVICE=usb-sim $(PY) -m pytest -q tests/test_end_to_end.py tests/test_properties.py

sanitize: venv $(OUT)/test/core_tests-asan $(OUT)/sim/fixray-sim-asan
	$(OUT)/test/core_tests-asan tests/vectors
	FIXRAY_SIM_VARIANT=asan FIXRAY_PROPERTY_EXAMPLES=20 $(PY) -m pytest -q tests/test_end_to_end.py tests/test_properties.py

# --- the main job ------------------------------------------------------------------------
demo: venv sim
	$(FIXRAY) render demo -o $(OUT)/demo.png --check --diff $(OUT)/demo-diff.png

clean:
	rm -rf $(OUT)

# --- the core as a shared library with per-pixel probes, for tests/probe.py ------------------
$(OUT)/test/libfrprobe.so: tests/c/probe.c tests/c/fr_probe.h $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 -fPIC -shared -DFR_PROBE -o $@ tests/c/probe.c $(PROTO) $(CORE)

$(OUT)/test/libfrprobe-asan.so: tests/c/probe.c tests/c/fr_probe.h $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 -fPIC -shared -DFR_PROBE -fsanitize=undefined -fno-sanitize-recover=all -o $@ tests/c/probe.c $(PROTO) $(CORE)

# --- real boards: Cortex-M images, run under QEMU by the tests -------------------------
include firmware/ports/boards.mk
include firmware/ports/uno/uno.mk
