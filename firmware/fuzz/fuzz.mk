# fuzz.mk - libFuzzer builds and runs of the firmware's parsers and control loop (clang-14 +
# libclang-rt-14-dev):
#   make -f firmware/fuzz/fuzz.mk [SRC=.] [OUT=build/fuzz] [SECONDS=60]   run every target
#   make -f firmware/fuzz/fuzz.mk coverage [SRC=.] [OUT=build/fuzz]        line coverage of the core
# One binary per target of fuzz_targets.h, ASan + UBSan. Each starts from the structured seeds of
# fuzz_seeds.h (written to $(OUT)/seeds/<name> by fuzz_seed_writer) and keeps what it finds in
# $(OUT)/corpus/<name>. `coverage` replays both with a profiling build of every target and prints
# llvm-cov's report of firmware/core (the control target is what reaches pd_control.c).
SRC ?= .
OUT ?= build/fuzz
SECONDS ?= 60
CLANG ?= $(shell command -v clang-14 || command -v clang)
PROFDATA ?= $(shell command -v llvm-profdata-14 || command -v llvm-profdata)
LLVMCOV ?= $(shell command -v llvm-cov-14 || command -v llvm-cov)
TARGETS := ft_sensor dynamixel slcan host control
CORE := dynamixel ft_sensor hand hand_config kinematics pd_control servo_map slcan supervisor
CORE_SRCS := $(addprefix $(SRC)/firmware/core/,$(addsuffix .c,$(CORE)))
SRCS := $(CORE_SRCS) $(addprefix $(SRC)/firmware/fuzz/,fuzz_targets.c fuzz_control.c)
DEPS := $(SRCS) $(SRC)/firmware/fuzz/libfuzzer_main.c $(wildcard $(SRC)/firmware/core/include/softgrasp_fw/*.h) \
  $(wildcard $(SRC)/firmware/fuzz/*.h) $(SRC)/tests/firmware/fw_sim.h
INCLUDES := -I$(SRC)/firmware/core/include -I$(SRC)/firmware/ports -I$(SRC)/firmware/fuzz -I$(SRC)/tests/firmware
CFLAGS := -std=c11 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -Wall -Wextra -Werror -DSG_PORT=SG_PORT_POSIX $(INCLUDES)
COVFLAGS := -std=c11 -g -O1 -fsanitize=fuzzer -fprofile-instr-generate -fcoverage-mapping -DSG_PORT=SG_PORT_POSIX $(INCLUDES)

.PHONY: all run seeds coverage
all: run

need-clang = @test -n "$(CLANG)" || { echo "fuzz: clang not found (make deps installs clang-14, libclang-rt-14-dev)"; exit 2; }

$(OUT)/fuzz_%: $(DEPS)
	$(need-clang)
	@mkdir -p $(OUT)
	$(CLANG) $(CFLAGS) -DSG_FUZZ_TARGET=sg_fuzz_$* $(SRCS) $(SRC)/firmware/fuzz/libfuzzer_main.c -lm -o $@

$(OUT)/cov_%: $(DEPS)
	$(need-clang)
	@mkdir -p $(OUT)
	$(CLANG) $(COVFLAGS) -DSG_FUZZ_TARGET=sg_fuzz_$* $(SRCS) $(SRC)/firmware/fuzz/libfuzzer_main.c -lm -o $@

$(OUT)/fuzz_seed_writer: $(SRC)/firmware/fuzz/fuzz_seed_writer.c $(SRC)/firmware/fuzz/fuzz_seeds.c $(DEPS)
	$(need-clang)
	@mkdir -p $(OUT)
	$(CLANG) -std=c11 -O1 -Wall -Wextra -Werror -DSG_PORT=SG_PORT_POSIX $(INCLUDES) $(SRC)/firmware/fuzz/fuzz_seed_writer.c \
	  $(SRC)/firmware/fuzz/fuzz_seeds.c $(SRC)/firmware/core/dynamixel.c $(SRC)/firmware/core/hand_config.c -lm -o $@

seeds: $(OUT)/fuzz_seed_writer
	@rm -rf $(OUT)/seeds
	$(OUT)/fuzz_seed_writer $(OUT)/seeds

run: $(addprefix $(OUT)/fuzz_,$(TARGETS)) seeds
	@for t in $(TARGETS); do \
	  mkdir -p $(OUT)/corpus/$$t; \
	  echo "fuzz: $$t for $(SECONDS) s (seeds: $(OUT)/seeds/$$t)"; \
	  $(OUT)/fuzz_$$t -max_total_time=$(SECONDS) -print_final_stats=1 $(OUT)/corpus/$$t $(OUT)/seeds/$$t 2>&1 | tail -n 12; \
	  test $${PIPESTATUS[0]} -eq 0 || exit 1; \
	done

coverage: SHELL := /bin/bash
run: SHELL := /bin/bash
coverage: $(addprefix $(OUT)/cov_,$(TARGETS)) seeds
	@test -n "$(PROFDATA)" -a -n "$(LLVMCOV)" || { echo "fuzz: llvm-profdata/llvm-cov not found (llvm-14)"; exit 2; }
	@rm -rf $(OUT)/cov && mkdir -p $(OUT)/cov
	@for t in $(TARGETS); do \
	  mkdir -p $(OUT)/corpus/$$t; \
	  LLVM_PROFILE_FILE=$(OUT)/cov/$$t.profraw $(OUT)/cov_$$t -runs=0 $(OUT)/corpus/$$t $(OUT)/seeds/$$t >$(OUT)/cov/$$t.log 2>&1 || \
	    { echo "fuzz: replaying $$t's corpus failed (see $(OUT)/cov/$$t.log)"; exit 1; }; \
	done
	@$(PROFDATA) merge -sparse $(OUT)/cov/*.profraw -o $(OUT)/cov/all.profdata
	@echo "fuzz: line coverage of firmware/core by the corpora and seeds of every target ($(OUT)/cov)"
	@$(LLVMCOV) report $(OUT)/cov_control $(addprefix -object $(OUT)/cov_,$(filter-out control,$(TARGETS))) \
	  -instr-profile=$(OUT)/cov/all.profdata $(CORE_SRCS)
