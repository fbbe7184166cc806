# The Linux node build/landd (runtime/linux/: SocketCAN, epoll, the store file) and its
# host tests (tests/linux/). -D_GNU_SOURCE (signalfd, timerfd, SocketCAN headers) only
# here, so the portable core and node never see Linux APIs. runtime/host/: what every host
# program shares (the command line and its configuration, the parameter file): build/landd,
# build/replay and the firmware's replay-prep.
HOST_SRC := $(sort $(wildcard runtime/host/*.c))
HOST_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(HOST_SRC))
HOST_HEADERS := $(wildcard runtime/host/*.h)
NODE_CFLAGS = $(CFLAGS_ALL) -D_GNU_SOURCE -Iruntime/linux -Iruntime/host
NODE_SRC := $(sort $(wildcard runtime/linux/*.c))
NODE_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(NODE_SRC))
NODE_HEADERS := $(wildcard runtime/linux/*.h) $(HOST_HEADERS) $(PNODE_HEADERS)
# The node without runtime/linux: build/replay, and the tests that configure a detector
# through the command line.
NODE_TEST_OBJ := $(PNODE_OBJ) $(HOST_OBJ)
LINUX_TEST_OBJ := $(HOST_OBJ) $(BUILD)/runtime/linux/params_store.o $(BUILD)/runtime/linux/key_store.o $(PNODE_OBJ)
LINUX_TEST_SRC := $(sort $(wildcard tests/linux/test_*.c))
LINUX_TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(LINUX_TEST_SRC))
.PHONY: node unit test-unit

node: $(BUILD)/landd ## the Linux node, build/landd

$(BUILD)/runtime/linux/%.o: runtime/linux/%.c $(HEADERS) $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) -c $< -o $@

$(BUILD)/runtime/host/%.o: runtime/host/%.c $(HEADERS) $(HOST_HEADERS) $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/host -c $< -o $@

$(BUILD)/landd: $(NODE_OBJ) $(HOST_OBJ) $(PNODE_OBJ) $(BUILD)/liblandd.a
	$(CC) $(NODE_OBJ) $(HOST_OBJ) $(PNODE_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

$(BUILD)/tests/linux/%: tests/linux/%.c $(LINUX_TEST_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) $< $(LINUX_TEST_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

# Every host cmocka test: core, node, Linux. SPEC_UNIT_BIN are built against $(GEN) (so
# make test-spec-edit runs them on an edited spec); FIXTURE_BIN against the machinery's own
# fixture spec (mk/fixtures.mk), whatever spec/ holds.
SPEC_UNIT_BIN := $(filter-out $(patsubst %,$(BUILD)/%,$(FIXTURE_TESTS)),$(CORE_TEST_BIN) $(NODE_TEST_BIN) $(LINUX_TEST_BIN))
UNIT_BIN := $(SPEC_UNIT_BIN) $(FIXTURE_BIN)
unit: $(UNIT_BIN) ## build every host cmocka test (tests/core, tests/node, tests/linux)

test-unit: unit ## run every host cmocka test
	@tests/run-binaries $(UNIT_BIN)
