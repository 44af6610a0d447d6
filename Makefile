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

.PHONY: all demo test test-c test-py sanitize sim venv clean help

all: sim venv

help:
	@echo "make demo      render the demo scene on the simulated device -> out/demo.png"
	@echo "make test      every test (C unit tests, vectors, end-to-end, properties)"
	@echo "make sanitize  C tests and end-to-end renders under ASan + UBSan"
	@echo "make sim       build the simulated device (out/sim/fixray-sim)"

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
	$(CC) $(CSTD) $(CFLAGS) -o $@ $(POSIX) $(PROTO) $(CORE) -pthread

$(OUT)/sim/fixray-sim-asan: $(CORE) $(PROTO) $(POSIX) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(SAN) -o $@ $(POSIX) $(PROTO) $(CORE) -pthread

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
	$(PY) -m pytest -q

test: test-c test-py sanitize

sanitize: venv $(OUT)/test/core_tests-asan $(OUT)/sim/fixray-sim-asan
	$(OUT)/test/core_tests-asan tests/vectors
	FIXRAY_SIM_VARIANT=asan FIXRAY_PROPERTY_EXAMPLES=20 $(PY) -m pytest -q tests/test_end_to_end.py tests/test_properties.py

# --- the main job ------------------------------------------------------------------------
demo: venv sim
	$(FIXRAY) render demo -o $(OUT)/demo.png --check --diff $(OUT)/demo-diff.png

clean:
	rm -rf $(OUT)
