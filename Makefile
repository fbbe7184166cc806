# landd: spec/ -> generator/ -> gen/ (committed) + runtime/ -> node, tests, cross build.
# `make` regenerates gen/ from the spec and builds; `make test` checks gen/ is fresh and runs
# every test; `make demo` runs the node on vcan with a scripted flight.

PYTHON ?= python3
CC ?= gcc
BUILD ?= build
# The generated sources built against (make test-e2e builds a variant's).
GEN ?= gen
OPT ?= -O2 -g
STRICT := -std=c11 -Wall -Wextra -Werror -pedantic
CFLAGS_ALL = $(STRICT) $(OPT) $(EXTRA_CFLAGS) $(VEHICLE_DEFS) -Iruntime/core -I$(GEN)
LDLIBS_ALL = $(EXTRA_LDFLAGS) -lm

CORE_SRC := runtime/core/landd.c runtime/core/landd_codec.c runtime/core/landd_e2e.c
# Which vehicles' tables the build holds (all by default); the others are left out.
ALL_VEHICLES := $(patsubst $(GEN)/landd_vehicle_%.c,%,$(sort $(wildcard $(GEN)/landd_vehicle_*.c)))
VEHICLES ?= $(ALL_VEHICLES)
OMITTED := $(filter-out $(VEHICLES),$(ALL_VEHICLES))
VEHICLE_DEFS := $(foreach v,$(OMITTED),-DLANDD_OMIT_VEHICLE_$(shell echo $(v) | tr a-z A-Z))
GEN_SRC := $(filter-out $(foreach v,$(OMITTED),$(GEN)/landd_vehicle_$(v).c),$(sort $(wildcard $(GEN)/*.c)))
LIB_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(CORE_SRC) $(GEN_SRC))
HEADERS := $(wildcard runtime/core/*.h $(GEN)/*.h)

UNIT_SRC := $(sort $(wildcard tests/unit/test_*.c))
UNIT_BIN := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(UNIT_SRC))
UNIT_HELPERS := tests/unit/scenario.c

.PHONY: all gen check-gen lib unit test test-unit test-generator deps cross demo clean

all: gen
	$(MAKE) lib node

gen:
	$(PYTHON) -m generator

check-gen:
	$(PYTHON) -m generator --check

deps:
	@scripts/install-deps

lib: $(BUILD)/liblandd.a

$(BUILD)/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(BUILD)/liblandd.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/tests/%: tests/unit/%.c $(UNIT_HELPERS) tests/unit/scenario.h $(BUILD)/liblandd.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Itests/unit $< $(UNIT_HELPERS) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

unit: $(UNIT_BIN)

test-unit: unit
	@tests/run-binaries $(UNIT_BIN)

# Packs/unpacks frames with the generated codecs for tests/generator/test_frames.py (cantools interop).
CODEC_TOOL := $(BUILD)/tests/codec_tool
$(CODEC_TOOL): tests/tools/codec_tool.c $(BUILD)/liblandd.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) $< $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

test-generator: $(CODEC_TOOL)
	$(PYTHON) -m pytest -q tests/generator

# Every test, in order of cost; the first failure stops it. The vcan part runs natively
# or in one VM (scripts/with-vcan), never skipped.
test: deps
	$(MAKE) check-gen
	$(MAKE) test-generator
	$(MAKE) test-unit
	$(MAKE) test-e2e
	$(MAKE) test-tools
	$(MAKE) test-replay
	$(MAKE) test-hardening-host
	$(MAKE) test-bus
	$(MAKE) verify

# ---- node section: the Linux node build/landd (runtime/linux/) -------------------------
# Same strict flags as the library; -D_GNU_SOURCE (signalfd, timerfd, SocketCAN headers)
# only for runtime/linux, so the portable core and tables never see Linux APIs.
NODE_CFLAGS = $(CFLAGS_ALL) -D_GNU_SOURCE -Iruntime/linux
NODE_SRC := $(sort $(wildcard runtime/linux/*.c))
NODE_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(NODE_SRC))
NODE_HEADERS := $(wildcard runtime/linux/*.h)
# The OS-free part of the node, linked into tests/unit/test_node (no main.c, no socketcan.c).
NODE_TEST_OBJ := $(patsubst %,$(BUILD)/runtime/linux/%.o,node cli params_file)
VCAN_C_SRC := $(sort $(wildcard tests/vcan/test_*.c))
VCAN_C_BIN := $(patsubst tests/vcan/%.c,$(BUILD)/tests/vcan/%,$(VCAN_C_SRC))

.PHONY: node test-vcan-c

node: $(BUILD)/landd

$(BUILD)/runtime/linux/%.o: runtime/linux/%.c $(HEADERS) $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) -c $< -o $@

$(BUILD)/landd: $(NODE_OBJ) $(BUILD)/liblandd.a
	$(CC) $(NODE_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

# Overrides the generic unit-test rule for this one binary: it needs the node objects.
$(BUILD)/tests/test_node: tests/unit/test_node.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/linux $< $(NODE_TEST_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

# SocketCAN tests: built on the host, run where vcan0 exists (natively or in a VM).
VCAN_C_OBJ := $(BUILD)/runtime/linux/socketcan.o $(NODE_TEST_OBJ)
$(BUILD)/tests/vcan/%: tests/vcan/%.c $(VCAN_C_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) $< $(VCAN_C_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

test-vcan-c: $(VCAN_C_BIN)
	scripts/with-vcan tests/run-binaries $(abspath $(VCAN_C_BIN))
# ---- end of node section ----------------------------------------------------------------

# Model check of every vehicle's state machine (gen/landd_*.pml, spin): the disarm and
# state-chain properties hold for every behaviour of the abstracted detector.
.PHONY: verify
verify:
	scripts/verify

# Cortex-M4 build of the portable core and tables: proves it needs no OS and reports its size.
CROSS_CC ?= arm-none-eabi-gcc
CROSS_FLAGS = $(STRICT) $(VEHICLE_DEFS) -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os -fno-math-errno \
               -ffunction-sections -fdata-sections -Iruntime/core -Igen
CROSS_OBJ := $(patsubst %.c,$(BUILD)/cross/%.o,$(CORE_SRC) $(GEN_SRC))

$(BUILD)/cross/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CROSS_CC) $(CROSS_FLAGS) -c $< -o $@

cross: deps $(CROSS_OBJ)
	arm-none-eabi-size -t $(CROSS_OBJ)

# The main job: the node on vcan fed the built-in scripted flight (landtools/flight.py).
demo: deps
	$(MAKE) node
	scripts/with-vcan $(PYTHON) -m landtools.demo

clean:
	rm -rf $(BUILD)

# --- replay --- PX4 flight logs replayed through landd (tools/replay.c, landtools replay; docs/replay.md)
# `make replay LOGS=dir` converts every .ulg in dir, runs the offline harness and (BUS=1, the
# default) the node on vcan0 through scripts/with-vcan, compares with PX4's own detector and
# prints one table; PNG timelines and JSON land in REPLAY_OUT.
REPLAY_BIN := $(BUILD)/replay
LOGS ?= ../shared/logs
# More generations, fixed wing, VTOL (its README's table gives each log's targets).
LOGS_GEN ?= ../shared/logs-generations
BUS ?= 1
REPLAY_OUT ?= $(BUILD)/replay-results
.PHONY: replay test-tools test-replay test-replay-generations

$(REPLAY_BIN): tools/replay.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(HEADERS) $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/linux $< $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

replay: $(REPLAY_BIN) $(if $(filter 1,$(BUS)),$(BUILD)/landd)
	$(PYTHON) -m landtools replay --out $(REPLAY_OUT) --json $(REPLAY_OUT)/results.json $(if $(filter 1,$(BUS)),--bus) $(LOGS)

test-tools: $(REPLAY_BIN)
	$(PYTHON) -m pytest -q tests/tools

# An extra check in make test, offline only (~10 s): the targets of docs/replay.md on the
# real logs when LOGS exists. The project's own tests never need them (tests/tools writes
# its own small ULogs), so without the folder this says so and checks nothing.
test-replay: $(REPLAY_BIN)
	@if [ -d "$(LOGS)" ]; then $(PYTHON) -m landtools replay --check --out $(REPLAY_OUT) $(LOGS); \
	else echo "test-replay: no $(LOGS): PX4 log agreement not checked (an optional extra)"; fi

# The same for LOGS_GEN, offline, against the targets its README's table gives per log (landed
# agreement at least the model's less 0.2 points, every PX4 landed transition); logs without
# a model figure (fixed wing, VTOL) are listed, not checked.
test-replay-generations: $(REPLAY_BIN)
	@if [ -f "$(LOGS_GEN)/README.md" ]; then $(PYTHON) -m landtools replay --no-png --check \
	    --targets $(LOGS_GEN)/README.md --out $(REPLAY_OUT)/generations $(LOGS_GEN); \
	else echo "test-replay-generations: no $(LOGS_GEN)/README.md: not checked (an optional extra)"; fi
# --- end of replay ---

# --- vcan tests and demo --- (tests/vcan/run, landtools/demo.py, landtools/flight.py)
# Both run where vcan0 exists, natively or in the one VM that scripts/with-vcan boots.
# test-vcan: the shell smoke test, the cmocka binaries of build/tests/vcan and the pytest
# scenarios (tests/vcan/test_scenarios.py); last line "vcan: N passed, M failed".
.PHONY: test-vcan
test-vcan: $(BUILD)/landd $(VCAN_C_BIN) e2e-node
	scripts/with-vcan tests/vcan/run
# --- end of vcan tests and demo ---

# --- engineer tools --- (issue 8: docs, diagrams, landmon, landplot, landparam)
# gen/params.md and gen/landd_<vehicle>.dot come from `make gen` (generator/docs.py) and are
# checked fresh with the rest of gen/. The SVGs are not committed: their bytes depend on the
# graphviz version and the fonts installed, so `make diagrams` renders them into build/.
DOT_SRC := $(sort $(wildcard gen/landd_*.dot))
DIAGRAMS := $(patsubst gen/%.dot,$(BUILD)/diagrams/%.svg,$(DOT_SRC))
.PHONY: diagrams
diagrams: $(DIAGRAMS)

$(BUILD)/diagrams/%.svg: gen/%.dot
	@mkdir -p $(dir $@)
	dot -Tsvg $< -o $@

# The parameter store and --save-params (runtime/linux/params_store.c): a unit test of
# its own, linked with the command line; it runs in test-unit with the other binaries.
STORE_TEST_OBJ := $(patsubst %,$(BUILD)/runtime/linux/%.o,cli params_file params_store)
$(BUILD)/tests/test_params_store: tests/unit/test_params_store.c $(STORE_TEST_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) $< $(STORE_TEST_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

# The parameter protocol's node side (runtime/linux/param_proto.c), in test-unit too.
$(BUILD)/tests/test_param_proto: tests/unit/test_param_proto.c $(BUILD)/runtime/linux/param_proto.o $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) $< $(BUILD)/runtime/linux/param_proto.o $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

# docs/landmon.txt and docs/landplot.png: the monitor's view and the plot of the scripted
# normal flight (landtools/flight.py) run through the node's logic (build/replay); the test
# tests/tools/test_tool_docs.py checks the text is what the tools render now.
.PHONY: docs-tools
DOCS_T := 17.3
docs-tools: $(REPLAY_BIN)
	@mkdir -p $(BUILD)/docs
	$(PYTHON) -m landtools flight log --scenario normal > $(BUILD)/docs/normal.log
	$(REPLAY_BIN) -o $(BUILD)/docs/landd.log $(BUILD)/docs/normal.log
	$(PYTHON) -m landtools monitor --log $(BUILD)/docs/normal.log $(BUILD)/docs/landd.log --at $(DOCS_T) > docs/landmon.txt
	$(PYTHON) -m landtools plot $(BUILD)/docs/normal.log -o docs/landplot.png --title "landtools flight normal, through landd"

# tests/tools/test_landmon.py decodes frames the generated C packs (codec_tool).
test-tools: $(CODEC_TOOL) $(BUILD)/landd
# --- end of engineer tools ---

# --- bench --- speed, size and latency against baselines measured in the same run (bench/, issue 7)
# `make bench` prints one table and writes bench/RESULTS.md; not part of `make test`. The vcan
# figures run in one scripts/with-vcan call (a VM where the kernel lacks vcan).
BENCH_BIN := $(BUILD)/bench
BENCH_NODE_CFLAGS = $(CFLAGS_ALL) -D_GNU_SOURCE -Iruntime/linux -Ibench
.PHONY: bench bench-bins

$(BENCH_BIN)/step_bench: bench/step_bench.c bench/mc_direct.c bench/mc_direct.h $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(HEADERS) $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(BENCH_NODE_CFLAGS) bench/step_bench.c bench/mc_direct.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

$(BENCH_BIN)/%: bench/%.c bench/vcan_util.h $(BUILD)/liblandd.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(BENCH_NODE_CFLAGS) $< $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

bench-bins: $(BUILD)/landd $(BENCH_BIN)/step_bench $(BENCH_BIN)/flood $(BENCH_BIN)/latency $(BENCH_BIN)/echo

bench: deps
	$(MAKE) bench-bins
	$(PYTHON) bench/run --logs "$(LOGS)"
# --- end of bench ---

# --- hardening --- (issue 6: sanitizers, valgrind, fuzzing; tests/fuzz/, tests/hardening/)
# test-asan: every unit test, and the offline node (build/replay) through the scripted
# flights, built with clang under ASan + UBSan in their own build dir (SAN_BUILD);
# test-vcan-asan: the vcan cmocka binaries and a subset of the bus scenarios with the
# ASan node (one more VM boot); test-valgrind: the node logic through full scripted
# flights under valgrind; fuzz: the libFuzzer targets for FUZZ_SECONDS each.
SAN_BUILD ?= build/asan
SAN_CFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
SAN_VARS = CC=clang EXTRA_CFLAGS="$(SAN_CFLAGS)" EXTRA_LDFLAGS="-fsanitize=address,undefined"
SAN_MAKE = $(MAKE) --no-print-directory BUILD=$(SAN_BUILD) $(SAN_VARS)
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
           UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
FLIGHTS := normal bad_frames bounce sensor_loss range_out
FUZZ_BUILD ?= build/fuzz
FUZZ_SECONDS ?= 30
FUZZ_INSTR := -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer \
              -fprofile-instr-generate -fcoverage-mapping
FUZZ_TARGETS := $(patsubst tests/fuzz/%.c,$(FUZZ_BUILD)/%,$(wildcard tests/fuzz/fuzz_*.c))
.PHONY: test-asan test-vcan-asan test-valgrind fuzz fuzz-bins test-hardening test-hardening-host

test-asan: $(REPLAY_BIN)
	$(SAN_MAKE) unit node $(SAN_BUILD)/replay $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN))
	$(SAN_ENV) tests/run-binaries $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(UNIT_BIN))
	$(SAN_ENV) tests/hardening/flights $(SAN_BUILD)/replay $(FLIGHTS)

test-vcan-asan: test-asan $(BUILD)/landd
	scripts/with-vcan env LANDD_NODE=$(abspath $(SAN_BUILD)/landd) LANDD_PLAIN_NODE=$(abspath $(BUILD)/landd) \
	    tests/hardening/vcan-asan \
	    $(abspath $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN)))

test-valgrind: $(REPLAY_BIN)
	tests/hardening/flights --valgrind $(REPLAY_BIN) $(FLIGHTS)

$(FUZZ_BUILD)/fuzz_chain.h: tests/fuzz/gen_chain.py $(wildcard spec/*.yaml spec/vehicles/*.yaml)
	$(PYTHON) -m tests.fuzz.gen_chain spec $@

$(FUZZ_BUILD)/make_seeds: tests/fuzz/make_seeds.c $(BUILD)/liblandd.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -D_GNU_SOURCE $< $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

$(FUZZ_BUILD)/seeds/stamp: $(FUZZ_BUILD)/make_seeds landtools/flight.py gen/landd.dbc
	$(PYTHON) -m landtools flight log --scenario normal > $(FUZZ_BUILD)/flight-normal.log
	rm -rf $(FUZZ_BUILD)/seeds && $(FUZZ_BUILD)/make_seeds $(FUZZ_BUILD)/flight-normal.log $(FUZZ_BUILD)/seeds
	touch $@

$(FUZZ_BUILD)/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz_input.h tests/fuzz/fuzz_states.h $(FUZZ_BUILD)/fuzz_chain.h FORCE_FUZZ_LIB
	clang $(STRICT) -O1 -g $(FUZZ_INSTR) -fsanitize=fuzzer -D_GNU_SOURCE -Iruntime/core -Igen -Iruntime/linux \
	    -I$(FUZZ_BUILD) $< $(patsubst %,$(FUZZ_BUILD)/runtime/linux/%.o,node) $(FUZZ_BUILD)/liblandd.a -lm -o $@

.PHONY: FORCE_FUZZ_LIB
FORCE_FUZZ_LIB:
	$(MAKE) --no-print-directory BUILD=$(FUZZ_BUILD) CC=clang OPT="-O1 -g" EXTRA_CFLAGS="$(FUZZ_INSTR)" lib \
	    $(FUZZ_BUILD)/runtime/linux/node.o

# fuzz_node against the E2E variant spec (make e2e-gen): the node's E2E path, which the
# shipped spec never takes.
FUZZ_E2E_BUILD = $(FUZZ_BUILD)/e2e
$(FUZZ_BUILD)/fuzz_node_e2e: tests/fuzz/fuzz_node.c tests/fuzz/fuzz_input.h tests/fuzz/fuzz_states.h $(FUZZ_BUILD)/fuzz_chain.h e2e-gen
	$(MAKE) --no-print-directory BUILD=$(FUZZ_E2E_BUILD) GEN=$(E2E_DIR)/gen CC=clang OPT="-O1 -g" \
	    EXTRA_CFLAGS="$(FUZZ_INSTR)" lib $(FUZZ_E2E_BUILD)/runtime/linux/node.o
	clang $(STRICT) -O1 -g $(FUZZ_INSTR) -fsanitize=fuzzer -D_GNU_SOURCE -Iruntime/core -I$(E2E_DIR)/gen -Iruntime/linux \
	    -I$(FUZZ_BUILD) $< $(FUZZ_E2E_BUILD)/runtime/linux/node.o $(FUZZ_E2E_BUILD)/liblandd.a -lm -o $@

# Its seeds: the scripted flight with its frames protected, so that runs start in step.
$(FUZZ_BUILD)/seeds-e2e/stamp: tests/fuzz/make_seeds.c landtools/flight.py e2e-node
	@mkdir -p $(FUZZ_E2E_BUILD)
	$(CC) $(STRICT) $(OPT) -D_GNU_SOURCE -Iruntime/core -I$(E2E_DIR)/gen $< $(E2E_BUILD)/liblandd.a -lm \
	    -o $(FUZZ_E2E_BUILD)/make_seeds
	$(PYTHON) -m landtools flight log --scenario normal --dbc $(E2E_DIR)/gen/landd.dbc --spec $(E2E_DIR)/spec \
	    > $(FUZZ_E2E_BUILD)/flight-normal.log
	rm -rf $(FUZZ_BUILD)/seeds-e2e && $(FUZZ_E2E_BUILD)/make_seeds $(FUZZ_E2E_BUILD)/flight-normal.log \
	    $(FUZZ_BUILD)/seeds-e2e
	touch $@

fuzz-bins: $(FUZZ_TARGETS) $(FUZZ_BUILD)/fuzz_node_e2e $(FUZZ_BUILD)/seeds/stamp $(FUZZ_BUILD)/seeds-e2e/stamp

fuzz: deps fuzz-bins
	FUZZ_BUILD=$(FUZZ_BUILD) FUZZ_SECONDS=$(FUZZ_SECONDS) tests/fuzz/run

# cppcheck (MISRA C:2012 addon) and clang-tidy: zero findings in runtime/core and gen/,
# deviations justified in scripts/lint/misra-deviations.xml; runtime/linux reported.
.PHONY: lint
lint:
	scripts/lint/run

# make test runs test-hardening-host (about 3.5 minutes), then test-bus, which runs the
# vcan part of test-vcan-asan in the VM boot of the plain vcan suite.
test-hardening-host: lint test-asan test-valgrind
	$(MAKE) fuzz FUZZ_SECONDS=$(FUZZ_SECONDS)
test-hardening: test-hardening-host
	$(MAKE) test-vcan-asan
# --- end of hardening ---

# --- end-to-end protection (docs/e2e.md) ---
# The shipped spec protects no frame, so the E2E paths are built and tested from a variant
# of it (tests/e2e/make_spec.py): its own gen/ in $(E2E_DIR)/gen, and a node and cmocka
# test built against that in $(E2E_DIR)/build. tests/vcan/test_e2e.py flies that node.
E2E_DIR := $(BUILD)/e2e
E2E_BUILD := $(E2E_DIR)/build
E2E_MAKE = $(MAKE) --no-print-directory GEN=$(E2E_DIR)/gen BUILD=$(E2E_BUILD)
.PHONY: e2e-gen e2e-node test-e2e

e2e-gen:
	$(PYTHON) tests/e2e/make_spec.py spec $(E2E_DIR)/spec
	$(PYTHON) -m generator --spec $(E2E_DIR)/spec --out $(E2E_DIR)/gen

e2e-node: e2e-gen
	$(E2E_MAKE) node $(E2E_BUILD)/tests/test_node_e2e

$(BUILD)/tests/test_node_e2e: tests/e2e/test_node_e2e.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/linux $< $(NODE_TEST_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

# The cmocka test also under ASan + UBSan, as every unit test is (test-asan).
test-e2e: e2e-node
	@tests/run-binaries $(E2E_BUILD)/tests/test_node_e2e
	$(MAKE) --no-print-directory GEN=$(E2E_DIR)/gen BUILD=$(E2E_DIR)/asan $(SAN_VARS) $(E2E_DIR)/asan/tests/test_node_e2e
	@$(SAN_ENV) tests/run-binaries $(E2E_DIR)/asan/tests/test_node_e2e
	$(PYTHON) -m pytest -q tests/e2e

# Every vcan test in one VM boot (a boot costs a minute here): the plain suite
# (tests/vcan/run, as test-vcan) and the sanitizer subset (as test-vcan-asan). At the end of
# the file: its prerequisites use variables of the sections above, which make expands
# when it reads the rule.
.PHONY: test-bus
test-bus: $(BUILD)/landd $(VCAN_C_BIN) e2e-node
	$(SAN_MAKE) node $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN))
	scripts/with-vcan bash -c 'tests/vcan/run; plain=$$?; \
	    LANDD_NODE=$(abspath $(SAN_BUILD)/landd) LANDD_PLAIN_NODE=$(abspath $(BUILD)/landd) \
	    tests/hardening/vcan-asan $(abspath $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN))); san=$$?; \
	    echo "test-bus: plain suite exit $$plain, sanitizer subset exit $$san"; [ $$plain -eq 0 ] && [ $$san -eq 0 ]'
