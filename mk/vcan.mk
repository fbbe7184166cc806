# Tests on a real SocketCAN bus (tests/vcan/: the shell smoke test, cmocka binaries built on
# the host, the pytest scenarios). They run where vcan0 exists, natively or in the one VM
# that scripts/with-vcan boots; never skipped.
VCAN_C_SRC := $(sort $(wildcard tests/vcan/test_*.c))
VCAN_C_BIN := $(patsubst tests/vcan/%.c,$(BUILD)/tests/vcan/%,$(VCAN_C_SRC))
VCAN_C_OBJ := $(BUILD)/runtime/linux/socketcan.o $(NODE_TEST_OBJ)
.PHONY: test-vcan test-vcan-c test-bus dc-open-node

# The node built from the spec without secured sets (tests/vcan/make_open_spec.py): the
# shipped node refuses every DroneCAN param.GetSet set (it carries no MAC), so
# tests/vcan/test_dronecan_peer.py sets, saves and restarts on this one.
DC_OPEN_DIR := $(BUILD)/dc-open
dc-open-node: ## landd from the spec without secured sets, in build/dc-open (the DroneCAN peer test's sets)
	$(PYTHON) tests/vcan/make_open_spec.py spec $(DC_OPEN_DIR)/spec
	$(PYTHON) -m generator --spec $(DC_OPEN_DIR)/spec --out $(DC_OPEN_DIR)/gen
	$(MAKE) --no-print-directory GEN=$(DC_OPEN_DIR)/gen BUILD=$(DC_OPEN_DIR)/build node

$(BUILD)/tests/vcan/%: tests/vcan/%.c $(VCAN_C_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) $< $(VCAN_C_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

test-vcan-c: $(VCAN_C_BIN) ## only the vcan cmocka binaries
	scripts/with-vcan tests/run-binaries $(abspath $(VCAN_C_BIN))

# Last line "vcan: N passed, M failed".
test-vcan: $(BUILD)/landd $(VCAN_C_BIN) e2e-node secout-node dc-open-node ## the vcan suite: smoke test, cmocka, scenarios, faults, tools, E2E, secured outputs, DroneCAN peer
	scripts/with-vcan tests/vcan/run

# Every vcan test in one VM boot (a boot costs a minute here): the plain suite (as
# test-vcan) and the sanitizer subset (as test-vcan-asan). test-bus-bins builds what it runs
# and test-bus-run runs it without building: make test builds first, then runs the VM
# beside the host-only steps (scripts/test-steps), so no two makes build one file at once.
.PHONY: test-bus-bins test-bus-run
test-bus: test-bus-bins ## test-vcan and test-vcan-asan in one VM boot
	$(MAKE) --no-print-directory test-bus-run

test-bus-bins: check-gen $(BUILD)/landd $(VCAN_C_BIN) e2e-node secout-node dc-open-node
	$(SAN_MAKE) node $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN))

test-bus-run:
	scripts/with-vcan bash -c 'tests/vcan/run; plain=$$?; \
	    LANDD_NODE=$(abspath $(SAN_BUILD)/landd) LANDD_PLAIN_NODE=$(abspath $(BUILD)/landd) \
	    tests/hardening/vcan-asan $(abspath $(patsubst $(BUILD)/%,$(SAN_BUILD)/%,$(VCAN_C_BIN))); san=$$?; \
	    echo "test-bus: plain suite exit $$plain, sanitizer subset exit $$san"; [ $$plain -eq 0 ] && [ $$san -eq 0 ]'
