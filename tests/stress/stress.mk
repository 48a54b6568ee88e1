# Stress tests: random scenes from a seed (tests/stress/stress.c).
#
#   make stress [N=1000] [SEED=1]   build build/stress/fixel-stress (ASan +
#                                   UBSan, triangle IDs) and run N cases
#
# A failing case prints its seed and is kept as a scene file under
# build/stress-fail/SEED/; `build/stress/fixel-stress --case SEED` runs it again.

N ?= 1000
SEED ?= 1
STRESS_B := build/stress
REF_LIB_OBJ := $(filter-out $(B)/tools/ref/ref_main.o,$(REF_OBJ))

.PHONY: stress stress-build
$(B)/fixel-stress: $(B)/tests/stress/stress.o $(SIMLIB_OBJ) $(REF_LIB_OBJ) $(B)/libfixel.a
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS) -lm

stress-build:
	$(MAKE) B=$(STRESS_B) SAN=1 CPPFLAGS=-DFX_TRACK_IDS=1 $(STRESS_B)/fixel-stress

stress: stress-build
	ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	    $(STRESS_B)/fixel-stress --cases $(N) --seed $(SEED) --progress
