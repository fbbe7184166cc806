# Hardening: sanitizers, valgrind, fuzzing, lint (tests/fuzz/, tests/hardening/, scripts/lint/).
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

test-asan: $(REPLAY_BIN) ## every unit test and the offline node through scripted flights, ASan + UBSan
	$(SAN_MAKE) unit node $(SAN_BUILD)/replay $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN))
	$(SAN_ENV) tests/run-binaries $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(UNIT_BIN))
	$(SAN_ENV) tests/hardening/flights $(SAN_BUILD)/replay $(FLIGHTS)

test-vcan-asan: test-asan $(BUILD)/landd ## on vcan: socketcan tests and three scenarios with the ASan node, valgrind
	scripts/with-vcan env LANDD_NODE=$(abspath $(SAN_BUILD)/landd) LANDD_PLAIN_NODE=$(abspath $(BUILD)/landd) \
	    tests/hardening/vcan-asan \
	    $(abspath $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN)))

test-valgrind: $(REPLAY_BIN) ## the node logic through scripted flights under valgrind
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
	clang $(STRICT) -O1 -g $(FUZZ_INSTR) -fsanitize=fuzzer -D_GNU_SOURCE -Iruntime/core -Igen -Iruntime/node \
	    -I$(FUZZ_BUILD) $< $(FUZZ_BUILD)/runtime/node/node.o $(FUZZ_BUILD)/liblandd.a -lm -o $@

.PHONY: FORCE_FUZZ_LIB
FORCE_FUZZ_LIB:
	$(MAKE) --no-print-directory BUILD=$(FUZZ_BUILD) CC=clang OPT="-O1 -g" EXTRA_CFLAGS="$(FUZZ_INSTR)" lib \
	    $(FUZZ_BUILD)/runtime/node/node.o

# fuzz_node against the E2E variant spec (make e2e-gen): the node's E2E path, which the
# shipped spec never takes.
FUZZ_E2E_BUILD = $(FUZZ_BUILD)/e2e
$(FUZZ_BUILD)/fuzz_node_e2e: tests/fuzz/fuzz_node.c tests/fuzz/fuzz_input.h tests/fuzz/fuzz_states.h $(FUZZ_BUILD)/fuzz_chain.h e2e-gen
	$(MAKE) --no-print-directory BUILD=$(FUZZ_E2E_BUILD) GEN=$(E2E_DIR)/gen CC=clang OPT="-O1 -g" \
	    EXTRA_CFLAGS="$(FUZZ_INSTR)" lib $(FUZZ_E2E_BUILD)/runtime/node/node.o
	clang $(STRICT) -O1 -g $(FUZZ_INSTR) -fsanitize=fuzzer -D_GNU_SOURCE -Iruntime/core -I$(E2E_DIR)/gen -Iruntime/node \
	    -I$(FUZZ_BUILD) $< $(FUZZ_E2E_BUILD)/runtime/node/node.o $(FUZZ_E2E_BUILD)/liblandd.a -lm -o $@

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

fuzz: deps fuzz-bins ## libFuzzer targets, FUZZ_SECONDS each
	FUZZ_BUILD=$(FUZZ_BUILD) FUZZ_SECONDS=$(FUZZ_SECONDS) tests/fuzz/run

# cppcheck (MISRA C:2012 addon) and clang-tidy: zero findings in runtime/core, runtime/node
# and gen/, and (cppcheck) in firmware/ less its test-only files (FW_TEST_ONLY_SRC,
# mk/firmware.mk); deviations justified in scripts/lint/misra-deviations.xml; runtime/linux reported.
.PHONY: lint
lint: ## cppcheck (MISRA addon) and clang-tidy: zero findings where gated
	LINT_CACHE=$(BUILD)/lint FW_TEST_ONLY_SRC="$(FW_TEST_ONLY_SRC)" scripts/lint/run

# make test runs test-hardening-host (about 3.5 minutes), then test-bus, which runs the
# vcan part of test-vcan-asan in the VM boot of the plain vcan suite.
test-hardening-host: lint test-asan test-valgrind ## lint, sanitizers, valgrind, fuzzing (host only)
	$(MAKE) fuzz FUZZ_SECONDS=$(FUZZ_SECONDS)
test-hardening: test-hardening-host ## test-hardening-host and test-vcan-asan
	$(MAKE) test-vcan-asan
