# fixel benchmark: instructions per frame (host callgrind, Cortex-M0/M3 under
# QEMU), error against the reference renderer, RAM and code size, for every
# bundled benchmark scene x configuration x shading mode. Included at the end
# of the top-level Makefile (B, CC, ALL_CFLAGS, ... come from there);
# tools/bench/README.md has the whole story.
#
#   make bench                  everything: build/bench/results.csv, report.md, SCENE.svg
#   make bench BENCH_ARGS=--quick      the sphere scene, default configuration only
#   make build/fixel-bench build/fixel-benchplot    the driver and the report writer
#
# The benchmark is not a test (make test does not run it); tests/bench.sh
# tests the report writer on a small hand-written CSV.

BENCH_ARGS ?=
BENCH_JOBS ?= 2

.PHONY: bench bench-quick

all: $(B)/fixel-bench $(B)/fixel-benchplot

$(B)/fixel-bench: tools/bench/fixel-bench.sh
	@mkdir -p $(@D)
	cp $< $@.tmp && chmod +x $@.tmp && mv $@.tmp $@

$(B)/fixel-benchplot: $(B)/tools/bench/benchplot.o
	$(CC) $(ALL_CFLAGS) $^ -o $@ $(ALL_LDFLAGS) -lm

# The driver runs make itself (without this make's MAKEFLAGS), one build
# directory per configuration below $(B)/bench, with -j$(BENCH_JOBS), and runs
# as many measurements at a time.
bench: $(B)/fixel-bench $(B)/fixel-benchplot $(B)/fixel-sim $(B)/fixel-ref $(B)/fixel-diff
	B='$(B)' MAKE='$(MAKE)' FIXEL_CC='$(CC)' FIXEL_CFLAGS='$(CFLAGS)' \
	    FIXEL_CPPFLAGS='$(CPPFLAGS)' ARM_CC='$(ARM_CC)' ARM_SIZE='$(ARM_SIZE)' \
	    QEMU='$(QEMU)' $(B)/fixel-bench --jobs $(BENCH_JOBS) $(BENCH_ARGS)

bench-quick:
	$(MAKE) bench BENCH_ARGS='--quick $(BENCH_ARGS)'
