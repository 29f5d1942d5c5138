# softgrasp: the entry point. Quick start on a fresh Debian 12 machine (as root):
#   make demo     # plan the optimal 3-finger grasp of the apple, check it (eval, sim --hold, HIL)
#   make test     # build everything and run every suite
#   make hand     # the simulated hand kept up for your own `softgrasp run` (root; Ctrl-C stops it)
# Other targets: deps, deps-demo, build, install (PREFIX=...), firmware, fuzz, bench, bench-methods, flash (PORT=/dev/ttyUSB0), clean. SAN=1 builds with ASan+UBSan (own build dir).

SHELL := /bin/bash
JOBS  ?= $(shell nproc)
SAN   ?= 0
ifeq ($(SAN),1)
BUILD ?= build-san
CMAKE_FLAGS += -DSOFTGRASP_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
else
BUILD ?= build
CMAKE_FLAGS += -DCMAKE_BUILD_TYPE=Release
endif
SOFTGRASP := $(BUILD)/bin/softgrasp
# Python of the Python package's suite and bench: the venv of tools/install-pydeps.sh (Debian's
# python3 with mujoco, cantools, cvxpy, clarabel), else Debian's python3.
PY ?= $(shell [ -x /opt/softgrasp-venv/bin/python ] && echo /opt/softgrasp-venv/bin/python || echo /usr/bin/python3)

.PHONY: all deps deps-demo build build-demo firmware fuzz test demo hand bench bench-methods clean help flash hil install

all: build

help:
	@sed -n '1,7p' Makefile

# System packages (apt-get, idempotent; `apt-get update` only when something is missing):
# deps-demo what the demo and the served hand need; deps everything (tests, firmware, fuzzing,
# the Python package, Java, the browser, PyPI).
deps:
	@bash tools/install-deps.sh all
deps-demo:
	@bash tools/install-deps.sh demo

# Configured every time (about 1 s): packages installed since the last run (say, `make test`'s
# after `make demo`'s) are found, and what they enable (the Python package) is built.
build: deps
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > /dev/null
	cmake --build $(BUILD) -j $(JOBS)

# Only the programs `make demo` and `make hand` run: the CLI, the HIL, and the chain it starts
# (hub, firmware on the POSIX port, plant, bridge); no test, bench or Python target.
DEMO_TARGETS := softgrasp softgrasp-hil softgrasp-canhub softgrasp_fw_posix softgrasp-plant softgrasp-bridge
build-demo: deps-demo
	@cmake -S . -B $(BUILD) $(CMAKE_FLAGS) > /dev/null
	cmake --build $(BUILD) -j $(JOBS) --target $(DEMO_TARGETS)

# ARM cross builds of the hand firmware: $(BUILD)/firmware/softgrasp-{stm32f4.elf,bin,hex,qemu.elf},
# with a size report; fails over 64 KiB flash or 32 KiB static RAM (firmware/firmware.mk).
firmware: deps
	@$(MAKE) --no-print-directory -f firmware/firmware.mk SRC=. OUT=$(BUILD)/firmware

# libFuzzer (clang) runs of every firmware fuzz target (the parsers, the hand on the host bus, the
# hand with answering devices through the control law), FUZZ_SECONDS each (default 60), from the
# structured seeds of firmware/fuzz/fuzz_seeds.h; the core's line coverage by what they found; then
# the CLI fuzz harness (tools/cli_fuzz.py) for CLI_FUZZ_SECONDS (default 600); defect inputs are kept
# in $(BUILD)/fuzz/cli-defects. `make test` runs both briefly (test_fw_fuzz_smoke, test_cli_fuzz_smoke).
FUZZ_SECONDS ?= 60
CLI_FUZZ_SECONDS ?= 600
CLI_FUZZ_SEED ?= 1
fuzz: build
	@$(MAKE) --no-print-directory -f firmware/fuzz/fuzz.mk SRC=. OUT=$(BUILD)/fuzz SECONDS=$(FUZZ_SECONDS) run coverage
	/usr/bin/python3 tools/cli_fuzz.py --bin $(SOFTGRASP) --seconds $(CLI_FUZZ_SECONDS) --seed $(CLI_FUZZ_SEED) --keep $(BUILD)/fuzz/cli-defects

# The programs, the plot script, the examples and the docs under PREFIX (bin/, share/softgrasp/,
# share/doc/softgrasp/): make install PREFIX=/opt/softgrasp (default /usr/local).
PREFIX ?= /usr/local
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# (firmware after build, not beside it: under -j both would write $(BUILD)/firmware at once)
test: build
	@$(MAKE) --no-print-directory firmware
	@bash tests/run_suites.sh $(BUILD)/tests

DEMO_DIR := $(BUILD)/demo
demo: build-demo
	@mkdir -p $(DEMO_DIR)
	$(SOFTGRASP) plan examples/apple_plan.yaml --out $(DEMO_DIR)/apple_plan.json --view $(DEMO_DIR)/apple_plan.html
	@echo
	@echo "== the plan re-checked by softgrasp eval (its JSON read back) =="
	$(SOFTGRASP) eval $(DEMO_DIR)/apple_plan.json | tail -n 3
	@echo
	@echo "== the plan validated dynamically by softgrasp sim --hold (each load applied in turn) =="
	$(SOFTGRASP) sim --hold $(DEMO_DIR)/apple_plan.json --out $(DEMO_DIR) | tail -n 2
	@echo
	@echo "== the plan on the hand firmware (POSIX port) and the simulated plant: hardware in the loop (planned vs true peak normal force per finger) =="
	$(BUILD)/bin/softgrasp-hil --scenario nominal --plan $(DEMO_DIR)/apple_plan.json --out $(DEMO_DIR)/hil --loads 12 --summary
	@echo
	@echo "demo: plan $(DEMO_DIR)/apple_plan.json, 3D view $(DEMO_DIR)/apple_plan.html (open it in a browser), HIL plots $(DEMO_DIR)/hil/nominal/*.png"

# The simulated hand kept up for your own commands (root): firmware, plant (the object placed for
# PLAN) and bridge in the network namespace softgrasp-hand; prints the `ip netns exec
# softgrasp-hand softgrasp run ...` that runs PLAN on it; Ctrl-C stops it. PLAN defaults to the
# demo's plan (planned when missing).
PLAN ?= $(DEMO_DIR)/apple_plan.json
hand: build-demo
	@mkdir -p $(DEMO_DIR)
	@if [ ! -f "$(PLAN)" ]; then \
	  if [ "$(PLAN)" = "$(DEMO_DIR)/apple_plan.json" ]; then $(SOFTGRASP) plan examples/apple_plan.yaml --out $(PLAN) > /dev/null; \
	  else echo "make hand: PLAN=$(PLAN): no such file (write one with softgrasp plan ... --out $(PLAN))" >&2; exit 2; fi; fi
	$(BUILD)/bin/softgrasp-hil --serve --plan $(PLAN)

# Hardware-in-the-loop (root: a private network namespace): every scenario on the POSIX firmware
# (TARGET=qemu: the ARM image in QEMU); the plan of `make demo` (a preload plan for the hand's
# model, softgrasp_hand) is planned when missing.
TARGET ?= posix
HIL_DIR := $(BUILD)/hil
hil: build
	@if [ "$(TARGET)" = qemu ]; then $(MAKE) --no-print-directory firmware; fi
	@mkdir -p $(HIL_DIR)
	@test -f $(HIL_DIR)/apple_plan.json || $(SOFTGRASP) plan examples/apple_plan.yaml --out $(HIL_DIR)/apple_plan.json > /dev/null
	$(BUILD)/bin/softgrasp-hil --target $(TARGET) --plan $(HIL_DIR)/apple_plan.json --out $(HIL_DIR)

bench: build
	$(BUILD)/bench/bench_force_solver
	@echo
	@if ls $(BUILD)/python/softgrasp/_softgrasp*.so > /dev/null 2>&1; then \
	  echo "PYTHONPATH=$(BUILD)/python $(PY) python/bench/bench_force_solver.py $(BUILD)"; \
	  PYTHONPATH=$(BUILD)/python $(PY) python/bench/bench_force_solver.py $(BUILD); \
	else echo "bench: the Python package is not built (pybind11-dev missing?): its bench is skipped"; fi
	@echo
	$(BUILD)/bench/bench_synthesis 3
	@echo
	$(BUILD)/bench/bench_preload examples/apple_plan.yaml 3
	@echo
	$(BUILD)/bench/bench_can_hub
	@echo
	$(BUILD)/bench/bench_qemu_relay $(BUILD)
	@echo
	$(BUILD)/bench/bench_sim examples/sim_proposal_llr.yaml 5 $(SOFTGRASP)
	@echo
	$(BUILD)/bench/bench_sim_accuracy examples/sim_proposal_llr.yaml 5
	@echo
	$(BUILD)/bench/bench_plant
	@echo
	$(BUILD)/bench/bench_wakeup 10
	@echo
	@mkdir -p $(BUILD)/bench-hil && test -f $(BUILD)/bench-hil/apple_plan.json || $(SOFTGRASP) plan examples/apple_plan.yaml --out $(BUILD)/bench-hil/apple_plan.json > /dev/null
	$(BUILD)/bin/softgrasp-hil --bench --plan $(BUILD)/bench-hil/apple_plan.json --out $(BUILD)/bench-hil --no-plots --summary
	@echo
	@$(MAKE) --no-print-directory bench-methods

# The search methods of `softgrasp plan` (continuous, exhaustive, fd, stochastic) on the synthesis
# corpus (host/bench/corpus/synthesis_corpus.hpp): value, time and gap to the best per case (~10 min).
bench-methods: build
	$(BUILD)/bench/bench_synthesis_methods examples

# Flash the built firmware over the STM32 ROM bootloader: make flash PORT=/dev/ttyUSB0 [FLASH_ARGS=...]
# (softgrasp-flash --help; `$(BUILD)/bin/softgrasp-flash --list` shows the ports).
# (PORT is checked when make reads this file, before anything is built.)
ifneq ($(filter flash,$(MAKECMDGOALS)),)
ifeq ($(PORT),)
$(error make flash: no PORT given: make flash PORT=/dev/ttyUSB0 (ports: $(BUILD)/bin/softgrasp-flash --list))
endif
endif
flash: build
	@$(MAKE) --no-print-directory firmware
	$(BUILD)/bin/softgrasp-flash --port $(PORT) $(FLASH_ARGS) $(BUILD)/firmware/softgrasp-stm32f4.bin

clean:
	rm -rf build build-san
