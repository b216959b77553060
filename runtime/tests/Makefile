# Tests of the C runtime, built from runtime/ and a generated tree (GEN_DIR):
#   check     the API tests and the fuzz driver under -fsanitize=address,undefined
#   libfuzzer the same fuzz target built with clang's libFuzzer, run for LIBFUZZER_SECONDS
#   coverage  line coverage of runtime/src/nnvsic.c by the seeded fuzz driver (clang source
#             coverage, llvm-cov): fails below COV_MIN %; also reports the libFuzzer corpus's
#   sim_loop  the closed-loop driver (-O2), double; sim_loop_f32 the same in float32
# Called by the top Makefile (`make runtime-tests`) and by tests/test_runtime.py.

TESTS_DIR := $(patsubst %/,%,$(dir $(lastword $(MAKEFILE_LIST))))
RUNTIME_DIR := $(TESTS_DIR)/..
GEN_DIR ?= generated
OUT ?= build/rt-tests
CC ?= cc
FUZZ_RUNS ?= 3000
CLANG ?= clang
LLVM_PROFDATA ?= llvm-profdata
LLVM_COV ?= llvm-cov
LIBFUZZER_SECONDS ?= 20
COV_RUNS ?= 3000
COV_MIN ?= 95

include $(GEN_DIR)/nnvsic_generated.mk

WARN := -std=c99 -Wall -Wextra -Wpedantic -Wno-unused-parameter -Werror
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
INC := -I$(RUNTIME_DIR)/include -I$(GEN_DIR)
RT_SRCS := $(wildcard $(RUNTIME_DIR)/src/*.c)
SRCS := $(RT_SRCS) $(addprefix $(GEN_DIR)/,$(NNVSIC_GENERATED_SRCS))
SRCS_F32 := $(RT_SRCS) $(addprefix $(GEN_DIR)/,$(NNVSIC_GENERATED_SRCS_F32))
HDRS := $(wildcard $(RUNTIME_DIR)/include/*.h) $(wildcard $(GEN_DIR)/*.h)

.PHONY: check fuzz-seeded libfuzzer coverage
check: $(OUT)/test_runtime $(OUT)/fuzz_step
	$(OUT)/test_runtime
	$(OUT)/fuzz_step $(FUZZ_RUNS) 1

fuzz-seeded: $(OUT)/fuzz_step
	$(OUT)/fuzz_step $(FUZZ_RUNS) 1

# bounded: -max_total_time; the corpus stays in $(OUT)/corpus and grows from run to run
libfuzzer: $(OUT)/fuzz_step_lf $(OUT)/fuzz_step
	@mkdir -p $(OUT)/corpus $(OUT)/seeds
	$(OUT)/fuzz_step --seeds $(OUT)/seeds 64
	$(OUT)/fuzz_step_lf -max_total_time=$(LIBFUZZER_SECONDS) -max_len=4096 -seed=1 \
		-print_final_stats=1 $(OUT)/corpus $(OUT)/seeds 2>$(OUT)/libfuzzer.log || \
		{ tail -40 $(OUT)/libfuzzer.log; exit 1; }
	@grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" $(OUT)/libfuzzer.log || true

coverage: $(OUT)/fuzz_cov
	@rm -f $(OUT)/cov-*.profraw
	LLVM_PROFILE_FILE=$(OUT)/cov-seeded.profraw $(OUT)/fuzz_cov $(COV_RUNS) 1
	$(LLVM_PROFDATA) merge -o $(OUT)/cov-seeded.profdata $(OUT)/cov-seeded.profraw
	@$(LLVM_COV) report $(OUT)/fuzz_cov -instr-profile=$(OUT)/cov-seeded.profdata \
		$(RUNTIME_DIR)/src/nnvsic.c | awk '/nnvsic\.c/ { print "coverage of " $$1 \
		" by the seeded fuzz driver: lines " $$10 " (" $$8 - $$9 " of " $$8 "), regions " \
		$$4 ", branches " $$13; gsub("%", "", $$10); if ($$10 + 0 < $(COV_MIN)) { \
		print "below the goal of $(COV_MIN) %"; exit 1 } }'
	@if [ -n "$$(ls -A $(OUT)/corpus 2>/dev/null)" ]; then \
		LLVM_PROFILE_FILE=$(OUT)/cov-corpus.profraw $(OUT)/fuzz_cov --replay $(OUT)/corpus/*; \
		$(LLVM_PROFDATA) merge -o $(OUT)/cov-corpus.profdata $(OUT)/cov-corpus.profraw; \
		$(LLVM_COV) report $(OUT)/fuzz_cov -instr-profile=$(OUT)/cov-corpus.profdata \
		$(RUNTIME_DIR)/src/nnvsic.c | awk '/nnvsic\.c/ { print "coverage of " $$1 \
		" by the libFuzzer corpus: lines " $$10 ", regions " $$4 ", branches " $$13 }'; fi

$(OUT)/test_runtime: $(TESTS_DIR)/test_runtime.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O1 -g $(SAN) $(INC) $(TESTS_DIR)/test_runtime.c $(SRCS) -lm -o $@

$(OUT)/fuzz_step: $(TESTS_DIR)/fuzz_step.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O1 -g $(SAN) $(INC) $(TESTS_DIR)/fuzz_step.c $(SRCS) -lm -o $@

$(OUT)/fuzz_step_lf: $(TESTS_DIR)/fuzz_step.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CLANG) $(WARN) -O1 -g -DNNVSIC_LIBFUZZER -fsanitize=fuzzer,address,undefined \
		-fno-sanitize-recover=all $(INC) $(TESTS_DIR)/fuzz_step.c $(SRCS) -lm -o $@

$(OUT)/fuzz_cov: $(TESTS_DIR)/fuzz_step.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CLANG) $(WARN) -O1 -g -fprofile-instr-generate -fcoverage-mapping $(INC) \
		$(TESTS_DIR)/fuzz_step.c $(SRCS) -lm -o $@

$(OUT)/sim_loop: $(TESTS_DIR)/sim_loop.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O2 $(INC) $(TESTS_DIR)/sim_loop.c $(SRCS) -lm -o $@

$(OUT)/sim_loop_f32: $(TESTS_DIR)/sim_loop.c $(SRCS_F32) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O2 -DNNVSIC_FLOAT32 -Dcasadi_real=float $(INC) $(TESTS_DIR)/sim_loop.c \
		$(SRCS_F32) -lm -o $@
