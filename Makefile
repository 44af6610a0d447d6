# fixray - the two commands that matter: `make demo` and `make test`.
# Everything generated goes to out/ (ignored by git).

SHELL  := /bin/bash
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
FIXRAY := $(VENV)/bin/fixray
OUT    := out

.PHONY: bench-multi atlas mutate mutate-ci floors profile test-fuzz perf all demo test test-c test-py test-usb sanitize sim venv clean help fuzz fuzz-replay bench bench-link

all: sim venv

# the device builds (sim, its variants, board images), shipped with the package as well
include firmware/build.mk

help:
	@echo "make demo      render the demo scene on the simulated device -> out/demo.png"
	@echo "make test      every test (C unit tests, vectors, end-to-end, properties)"
	@echo "make sanitize  C tests and end-to-end renders under ASan + UBSan"
	@echo "make sim       build the simulated device (out/sim/fixray-sim)"
	@echo "make test-usb  the device suite again, through the simulated USB device (usb-sim)"
	@echo "make firmware BOARD=microbit|mps2-an385|mps2-an386|hifive1   board image (.elf .hex .bin)"
	@echo "make size      flash and static RAM per board"
	@echo "make stack BOARD=microbit   the deepest stack, from gcc's call graph -> out/fw/BOARD/stack.json"
	@echo "make test-boards  the board images under QEMU against the simulated device"
	@echo "make boards-report  re-measure the README's per-board figures"
	@echo "make test-pico the Raspberry Pi Pico's UF2 image under rp2040js against the simulated device"
	@echo "make fuzz      libFuzzer on the frame and scene decoders, FUZZ_SECONDS each (ASan+UBSan)"
	@echo "make bench-link  link-bound render at BENCH_BAUD -> out/bench/link.json (wall / link time)"
	@echo "make bench     every profile on every target -> docs/accuracy-vs-time.{md,png}"
	@echo "make bench-multi  N = 1, 2, 4, 8 paced devices on one frame -> docs/performance.md section, docs/multi-speedup.png"
	@echo "make profile [PROFILE_SCENE=demo PROFILE_BOARD=microbit PROFILE=fx64 PROFILE_SCALE=0.25]"
	@echo "               instructions per function and source line of a board image under QEMU"
	@echo "make firmware BOARD=uno [UNO_PROFILE=fx32-12]   Arduino Uno image; make test-uno runs it under simavr"
	@echo "make uno-report  re-measure the README's Uno figures (simavr)"
	@echo "make mutate    every mutation of tests/mutations.json must fail a test (make test runs the ci part)"
	@echo "make floors    re-measure the tests' floors and ceilings -> tests/measured.json"
	@echo "make atlas     every profile on every hard case -> docs/accuracy-atlas.{md,png}"

# --- host tool ---------------------------------------------------------------------------
$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[test]'
	touch $@

venv: $(VENV)/.installed

# --- C unit tests ------------------------------------------------------------------------
$(OUT)/test/core_tests: tests/c/core_tests.c tests/c/xorshift.h tests/c/cobs_tx.h $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 -g -o $@ tests/c/core_tests.c $(PROTO) $(CORE) -lm

$(OUT)/test/core_tests-asan: tests/c/core_tests.c tests/c/xorshift.h tests/c/cobs_tx.h $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(SAN) -o $@ tests/c/core_tests.c $(PROTO) $(CORE) -lm

# the same tests with the Cortex-M0's products (fr_umul32 from 16-bit halves), under UBSan:
# the board path of every bound, checked on this machine
$(OUT)/test/core_tests-halves: tests/c/core_tests.c tests/c/xorshift.h tests/c/cobs_tx.h $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(SAN) -DFR_SLOW_WIDE_MUL=1 -o $@ tests/c/core_tests.c $(PROTO) $(CORE) -lm

# the plane-shadow runs of fx32 (against brute force and 64-bit products) and of
# fx64 (against the segment test they stand in for), under UBSan
SPAN_TEST_DEPS := tests/c/span_check.h tests/c/xorshift.h $(HEADERS)
$(OUT)/test/fx32_span_tests: tests/c/fx32_span_tests.c $(SPAN_TEST_DEPS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(SAN) -DFR_PROFILE=FR_NUM_FX32 -DFR_FX32_FRAC=12 -o $@ tests/c/fx32_span_tests.c

$(OUT)/test/fx64_span_tests: tests/c/fx64_span_tests.c $(SPAN_TEST_DEPS) $(CORE)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(SAN) -o $@ tests/c/fx64_span_tests.c firmware/core/fr_fixed.c -lm

# fx64's highlight cone against the geometry it bounds, in double precision, under UBSan
$(OUT)/test/fx64_cone_tests: tests/c/fx64_cone_tests.c tests/c/xorshift.h $(HEADERS) $(CORE)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(SAN) -o $@ tests/c/fx64_cone_tests.c firmware/core/fr_fixed.c -lm

# the fixed-point library against wide references, under UBSan: with the
# host's products and with the M0's (fr_umul32 from 16-bit halves)
ARITH_TEST_DEPS := tests/c/arith_tests.c tests/c/xorshift.h $(HEADERS) firmware/core/fr_fixed.c
UBSAN := -fsanitize=undefined -fno-sanitize-recover=all -g
$(OUT)/test/arith_tests: $(ARITH_TEST_DEPS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(UBSAN) -o $@ tests/c/arith_tests.c firmware/core/fr_fixed.c -lm

$(OUT)/test/arith_tests-halves: $(ARITH_TEST_DEPS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 $(UBSAN) -DFR_SLOW_WIDE_MUL=1 -o $@ tests/c/arith_tests.c firmware/core/fr_fixed.c -lm

test-c: $(OUT)/test/core_tests $(OUT)/test/core_tests-halves $(OUT)/test/fx32_span_tests \
        $(OUT)/test/fx64_span_tests $(OUT)/test/fx64_cone_tests $(OUT)/test/arith_tests \
        $(OUT)/test/arith_tests-halves
	$(OUT)/test/arith_tests
	$(OUT)/test/arith_tests-halves
	$(OUT)/test/core_tests tests/vectors
	$(OUT)/test/core_tests-halves tests/vectors
	$(OUT)/test/fx32_span_tests
	$(OUT)/test/fx64_span_tests
	$(OUT)/test/fx64_cone_tests

test-py: venv sim
	$(PY) -m pytest -q --ignore=tests/test_boards.py --ignore=tests/test_uno.py \
	  --ignore=tests/test_pico.py --ignore=tests/test_determinism.py

test: test-c test-py test-usb sanitize test-boards test-pico test-uno fuzz-replay test-fuzz \
      mutate-ci

# --- the mutation check: each change of tests/mutations.json (firmware and host, one at a
# time, in a temporary copy of the tree) must make a test fail (tools/mutate.py). make test
# runs the entries marked "ci"; make mutate runs every one.
mutate: venv
	$(PY) tools/mutate.py

mutate-ci: venv
	$(PY) tools/mutate.py --set ci

# --- the tests' floors and ceilings, measured: tests/measured.json (tools/floors.py)
floors: venv sim
	$(PY) tools/floors.py

# the same device tests with every byte crossing pyusb's core and the simulated USB device
test-usb: venv sim
	FIXRAY_TEST_DEVICE=usb-sim $(PY) -m pytest -q tests/test_end_to_end.py tests/test_properties.py

sanitize: venv $(OUT)/test/core_tests-asan $(OUT)/sim/fixray-sim-asan
	$(OUT)/test/core_tests-asan tests/vectors
	FIXRAY_SIM_VARIANT=asan FIXRAY_PROPERTY_EXAMPLES=20 $(PY) -m pytest -q tests/test_end_to_end.py tests/test_properties.py

# --- fuzzing the device's decoders (tests/fuzz/) -----------------------------------------
# Small compiled limits so the fuzzer reaches "beyond the limits" and renders stay cheap.
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 15
FUZZ_DEFS    := -DFR_MAX_WIDTH=64 -DFR_MAX_SPHERES=8
FUZZ_HARNESS := frames scene
FUZZ_SRC     := $(PROTO) $(CORE) $(HEADERS) tests/fuzz/fuzz_check.h tests/c/cobs_tx.h

$(OUT)/fuzz/replay-%: tests/fuzz/fuzz_%.c tests/fuzz/standalone.c $(FUZZ_SRC)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) $(FUZZ_DEFS) -O1 $(SAN) -o $@ $< tests/fuzz/standalone.c $(PROTO) $(CORE)

$(OUT)/fuzz/libfuzzer-%: tests/fuzz/fuzz_%.c $(FUZZ_SRC)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(CSTD) $(FUZZ_DEFS) -O1 $(SAN) -fsanitize=fuzzer -o $@ $< $(PROTO) $(CORE)

# the committed corpus and every kept reproducer, with any compiler
fuzz-replay: $(FUZZ_HARNESS:%=$(OUT)/fuzz/replay-%)
	@for h in $(FUZZ_HARNESS); do \
	  $(OUT)/fuzz/replay-$$h tests/fuzz/corpus/$$h $$(ls -d tests/fuzz/crashes/$$h-* 2>/dev/null) || exit 1; \
	done

# new inputs go to out/fuzz/corpus-*; a crash is written to tests/fuzz/crashes/ (keep it)
fuzz: $(FUZZ_HARNESS:%=$(OUT)/fuzz/libfuzzer-%)
	@for h in $(FUZZ_HARNESS); do \
	  mkdir -p $(OUT)/fuzz/corpus-$$h tests/fuzz/crashes; \
	  $(OUT)/fuzz/libfuzzer-$$h -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
	    -artifact_prefix=tests/fuzz/crashes/$$h- $(OUT)/fuzz/corpus-$$h tests/fuzz/corpus/$$h \
	    2>&1 | grep -E "^(stat::number_of_executed_units|#[0-9]+ +DONE)|ERROR|invariant|SUMMARY|Test unit" ; \
	  test $${PIPESTATUS[0]} -eq 0 || exit 1; \
	done

# make test fuzzes where clang (libFuzzer) is installed and says so where it is not;
# CI sets FIXRAY_REQUIRE_FUZZ=1, under which a missing clang is a failure
test-fuzz:
	@if command -v $(FUZZ_CC) >/dev/null 2>&1; then $(MAKE) -s fuzz; \
	elif [ "$$FIXRAY_REQUIRE_FUZZ" = 1 ]; then \
	  echo "FIXRAY_REQUIRE_FUZZ=1 but $(FUZZ_CC) (libFuzzer) is not installed"; exit 1; \
	else echo "SKIPPED fuzzing: $(FUZZ_CC) (libFuzzer) not found (Debian: clang); the corpus was replayed"; fi

# --- link-bound benchmark: the simulator paced to a UART ---------------------------------
BENCH_BAUD ?= 460800
bench-link: venv sim
	@mkdir -p $(OUT)/bench
	$(PY) tools/bench_link.py --baud $(BENCH_BAUD) --out $(OUT)/bench/link.json

# --- the main job ------------------------------------------------------------------------
demo: venv sim
	$(FIXRAY) render demo -o $(OUT)/demo.png --check --diff $(OUT)/demo-diff.png

clean:
	rm -rf $(OUT)

# --- what accuracy costs: every profile x target (host/fixray/bench/run.py); board rows come
# from the qemu-* devices when they exist, else the report says they are missing
bench: venv sim
	$(FIXRAY) bench -o docs/accuracy-vs-time.md --plot docs/accuracy-vs-time.png --readme README.md

# --- the core as a shared library with per-pixel probes, for tests/probe.py ------------------
$(OUT)/test/libfrprobe.so: tests/c/probe.c tests/c/fr_probe.h $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 -fPIC -shared -include tests/c/fr_probe.h -o $@ tests/c/probe.c $(PROTO) $(CORE)

$(OUT)/test/libfrprobe-asan.so: tests/c/probe.c tests/c/fr_probe.h $(CORE) $(PROTO) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CSTD) -O1 -fPIC -shared -include tests/c/fr_probe.h -fsanitize=undefined -fno-sanitize-recover=all -o $@ tests/c/probe.c $(PROTO) $(CORE)

# --- many devices, one frame: N paced simulated devices on a link-bound frame (issue 20)
bench-multi: venv sim
	$(PY) tools/multi_bench.py --doc docs/performance.md --plot docs/multi-speedup.png

# --- what each piece of work costs: docs/performance.md, from the M3's own tick counts -----
PERF_DEVICE ?= qemu-mps2-an385
perf: venv sim
	$(PY) tools/perf_report.py --device $(PERF_DEVICE) --variants $(PERF_DEVICE)- --repeats 1 -o docs/performance.md

# --- where a board image's instructions go (tools/qemu_profile.py) ---------------------------
PROFILE_SCENE ?= demo
PROFILE_BOARD ?= microbit
PROFILE_SCALE ?= 0.25
profile: venv
	$(PY) tools/qemu_profile.py $(PROFILE_SCENE) --board $(PROFILE_BOARD) --scale $(PROFILE_SCALE) $(if $(PROFILE),--profile $(PROFILE))

# --- the hard cases, scored: docs/stability.md ----------------------------------------------
stability-report: venv sim $(OUT)/test/libfrprobe.so
	$(PY) tools/stability_report.py

# --- every profile on every hard case: docs/accuracy-atlas.{md,png} ---------------------------
FX_SIMS := $(foreach p,fx32-8 fx32-10 fx32-12 fx32-14 f32,$(OUT)/sim/fixray-sim-$(p))
atlas: venv sim $(FX_SIMS)
	$(PY) tools/accuracy_atlas.py
