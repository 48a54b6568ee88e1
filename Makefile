# fixel: plain Makefile.
#
#   make demo          build everything and render scenes/demo.scene to demo.png
#   make test          run the whole test suite (plain, sanitizers, Cortex-M0 checks)
#   make               build build/libfixel.a, build/fixel-sim and the tools
#   make install       PREFIX=/usr/local DESTDIR= : library, headers, fixel-sim
#   make update-golden re-render the golden images of tests/golden/
#
# Conventions: CROSS_COMPILE prefixes the tools; CC derives from it unless
# set; CFLAGS/CPPFLAGS/LDFLAGS from the command line are added to ours.

CROSS_COMPILE ?=
ifeq ($(origin CC),default)
CC := $(CROSS_COMPILE)gcc
endif
AR ?= ar
ifeq ($(origin AR),default)
AR := $(CROSS_COMPILE)ar
endif
PKG_CONFIG ?= pkg-config
PREFIX ?= /usr/local
DESTDIR ?=
B ?= build

WARN := -Wall -Wextra -Wshadow -Wconversion -Wdouble-promotion -Wstrict-prototypes \
        -Wmissing-prototypes -Wno-sign-conversion
FX_CFLAGS := -std=c11 -O2 -g $(WARN) -Iinclude
FX_CPPFLAGS := -D_POSIX_C_SOURCE=200809L
SAN ?=
ifeq ($(SAN),1)
FX_CFLAGS += -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FX_LDFLAGS += -fsanitize=address,undefined
endif
ALL_CFLAGS = $(FX_CPPFLAGS) $(CPPFLAGS) $(FX_CFLAGS) $(CFLAGS)
ALL_LDFLAGS = $(FX_LDFLAGS) $(LDFLAGS)

LIB_SRC := $(sort $(wildcard src/*.c))
LIB_OBJ := $(LIB_SRC:%.c=$(B)/%.o)
SIMLIB_SRC := sim/png.c sim/load.c
SIMLIB_OBJ := $(SIMLIB_SRC:%.c=$(B)/%.o)
TEST_SRC := $(sort $(wildcard tests/*.c))
TEST_OBJ := $(TEST_SRC:%.c=$(B)/%.o)
REF_SRC := $(sort $(wildcard tools/ref/*.c))
REF_OBJ := $(REF_SRC:%.c=$(B)/%.o)

PROGRAMS := $(B)/fixel-sim $(B)/fixel-meshgen $(B)/fixel-ref $(B)/fixel-diff $(B)/fixel-frametime

.PHONY: all lib demo test test-unit test-asan check-softfloat install update-golden clean help
all: $(B)/libfixel.a $(PROGRAMS)
lib: $(B)/libfixel.a

help:
	@sed -n '3,11p' Makefile

$(B)/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -MMD -MP -c $< -o $@

$(B)/libfixel.a: $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@
	$(AR) rcs $@ $^

$(B)/fixel-sim: $(B)/sim/main.o $(SIMLIB_OBJ) $(B)/libfixel.a
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS)

$(B)/fixel-meshgen: $(B)/tools/meshgen.o
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS) -lm

$(B)/fixel-ref: $(REF_OBJ) $(B)/sim/png.o
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS) -lm

$(B)/fixel-diff: $(B)/tools/diff.o $(B)/sim/png.o
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS) -lm

$(B)/fixel-frametime: $(B)/tools/frametime.o $(SIMLIB_OBJ) $(B)/libfixel.a
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS)

$(B)/fixel-tests: $(TEST_OBJ) $(SIMLIB_OBJ) $(B)/libfixel.a
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS) -lm

demo: $(B)/fixel-sim
	$(B)/fixel-sim scenes/demo.scene -o demo.png
	@echo "wrote demo.png"

# The whole suite: unit tests, the same under ASan+UBSan, the Cortex-M0
# soft-float check, the configuration matrix. tests/run.sh prints the
# total as its last line: "N passed, N failed".
test:
	@sh tests/run.sh

test-unit: $(B)/fixel-tests
	FIXEL_TEST_DIR=tests $(B)/fixel-tests

update-golden: $(B)/fixel-tests
	FIXEL_UPDATE_GOLDEN=1 FIXEL_TEST_DIR=tests $(B)/fixel-tests golden

install: $(B)/libfixel.a $(B)/fixel-sim
	install -d $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include/fixel $(DESTDIR)$(PREFIX)/bin
	install -m 644 $(B)/libfixel.a $(DESTDIR)$(PREFIX)/lib/
	install -m 644 include/fixel/*.h $(DESTDIR)$(PREFIX)/include/fixel/
	install -m 755 $(B)/fixel-sim $(DESTDIR)$(PREFIX)/bin/

clean:
	rm -rf build demo.png

-include $(shell find $(B) -name '*.d' 2>/dev/null)

# Cortex-M firmware (QEMU mps2-an385) and the scene-to-C tool.
-include port/cortex-m/firmware.mk

# Panel drivers, the Linux port (fixel-panel), the simulated panel, the
# panel firmware (after firmware.mk, whose variables it uses).
-include port/port.mk

# Benchmark: run time against error (make bench).
-include tools/bench/bench.mk

# Stress tests (make stress N=...) and fuzzing (make fuzz FUZZ_TIME=...).
-include tests/stress/stress.mk
-include tests/fuzz/fuzz.mk
