# Benchmarks (bench/): speed, size and latency against baselines measured in the same run.
# `make bench` prints one table and writes bench/RESULTS.md; not part of `make test`. The vcan
# figures run in one scripts/with-vcan call (a VM where the kernel lacks vcan).
BENCH_BIN := $(BUILD)/bench
BENCH_NODE_CFLAGS = $(CFLAGS_ALL) -D_GNU_SOURCE -Iruntime/linux -Iruntime/host -Ibench
.PHONY: bench bench-bins

$(BENCH_BIN)/step_bench: bench/step_bench.c bench/mc_direct.c bench/mc_direct.h $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(HEADERS) $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(BENCH_NODE_CFLAGS) bench/step_bench.c bench/mc_direct.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

$(BENCH_BIN)/%: bench/%.c bench/vcan_util.h $(BUILD)/liblandd.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(BENCH_NODE_CFLAGS) $< $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

bench-bins: $(BUILD)/landd $(BENCH_BIN)/step_bench $(BENCH_BIN)/flood $(BENCH_BIN)/latency $(BENCH_BIN)/echo

bench: deps ## one table of step cost, size, vcan throughput and latency; writes bench/RESULTS.md
	$(MAKE) bench-bins
	$(PYTHON) bench/run --logs "$(LOGS)"

# bench/run must keep running (it broke once, unnoticed, when `make cross` grew objects it
# did not expect): the whole of it but the vcan figures, on the scripted flights only, into
# a file of the build, checked for every figure's row. Part of `make test`.
.PHONY: test-bench
test-bench: deps
	$(MAKE) bench-bins
	$(PYTHON) bench/run --no-vcan --logs $(BUILD)/bench/no-real-logs --out $(BUILD)/bench/RESULTS.test.md >/dev/null
	$(PYTHON) tests/tools/check_bench_results.py $(BUILD)/bench/RESULTS.test.md
