# libFuzzer harnesses of the parsers and the renderer (tests/fuzz/).
#
#   make fuzz [FUZZ_TIME=60]   build with clang (-fsanitize=fuzzer,address,
#                              undefined) and run each harness FUZZ_TIME s
#
# Needs clang and its libFuzzer runtime (Debian: clang libclang-rt-NN-dev;
# sh tests/fuzz/setup.sh installs them). Not part of make test: .ci/run
# runs the fuzzers after it.

FUZZ_CC ?= clang
FUZZ_TIME ?= 60
FUZZ_B := build/fuzz
FUZZ_FLAGS := -std=c11 -g -O1 -Iinclude -D_POSIX_C_SOURCE=200809L \
              -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
FUZZ_BINS := $(FUZZ_B)/fuzz-scene $(FUZZ_B)/fuzz-obj $(FUZZ_B)/fuzz-render

.PHONY: fuzz fuzz-build
$(FUZZ_B)/fuzz-%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_common.h $(LIB_SRC) $(wildcard include/fixel/*.h)
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_FLAGS) $(LIB_SRC) $< -o $@

fuzz-build: $(FUZZ_BINS)

fuzz: fuzz-build
	sh tests/fuzz/run.sh $(FUZZ_TIME) $(FUZZ_B)
