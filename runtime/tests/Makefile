# Tests of the C runtime, built from runtime/ and a generated tree (GEN_DIR):
#   check     the API tests and the fuzz driver under -fsanitize=address,undefined
#   sim_loop  the closed-loop driver (-O2), double; sim_loop_f32 the same in float32
# Called by the top Makefile (`make runtime-tests`) and by tests/test_runtime.py.

TESTS_DIR := $(patsubst %/,%,$(dir $(lastword $(MAKEFILE_LIST))))
RUNTIME_DIR := $(TESTS_DIR)/..
GEN_DIR ?= generated
OUT ?= build/rt-tests
CC ?= cc
FUZZ_RUNS ?= 200000

include $(GEN_DIR)/nnvsic_generated.mk

WARN := -std=c99 -Wall -Wextra -Wpedantic -Wno-unused-parameter -Werror
SAN := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
INC := -I$(RUNTIME_DIR)/include -I$(GEN_DIR)
RT_SRCS := $(wildcard $(RUNTIME_DIR)/src/*.c)
SRCS := $(RT_SRCS) $(addprefix $(GEN_DIR)/,$(NNVSIC_GENERATED_SRCS))
SRCS_F32 := $(RT_SRCS) $(addprefix $(GEN_DIR)/,$(NNVSIC_GENERATED_SRCS_F32))
HDRS := $(wildcard $(RUNTIME_DIR)/include/*.h) $(wildcard $(GEN_DIR)/*.h)

.PHONY: check
check: $(OUT)/test_runtime $(OUT)/fuzz_step
	$(OUT)/test_runtime
	$(OUT)/fuzz_step $(FUZZ_RUNS) 1

$(OUT)/test_runtime: $(TESTS_DIR)/test_runtime.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O1 -g $(SAN) $(INC) $(TESTS_DIR)/test_runtime.c $(SRCS) -lm -o $@

$(OUT)/fuzz_step: $(TESTS_DIR)/fuzz_step.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O1 -g $(SAN) $(INC) $(TESTS_DIR)/fuzz_step.c $(SRCS) -lm -o $@

$(OUT)/sim_loop: $(TESTS_DIR)/sim_loop.c $(SRCS) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O2 $(INC) $(TESTS_DIR)/sim_loop.c $(SRCS) -lm -o $@

$(OUT)/sim_loop_f32: $(TESTS_DIR)/sim_loop.c $(SRCS_F32) $(HDRS)
	@mkdir -p $(OUT)
	$(CC) $(WARN) -O2 -DNNVSIC_FLOAT32 -Dcasadi_real=float $(INC) $(TESTS_DIR)/sim_loop.c \
		$(SRCS_F32) -lm -o $@
