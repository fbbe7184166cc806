# DroneCAN (UAVCAN v0): the portable transport (runtime/dronecan/), its cmocka tests
# (tests/dronecan/test_*.c, part of make test-unit) and the byte-exact comparison of the
# generated codecs (gen/landd_dronecan.[ch], spec/dronecan.yaml) and the transport with the
# dronecan package (tests/dronecan/test_codec_vs_dronecan.py, make test-dronecan).
DRONECAN_CFLAGS = $(CFLAGS_ALL) -Iruntime/dronecan
DRONECAN_SRC := $(sort $(wildcard runtime/dronecan/*.c))
DRONECAN_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(DRONECAN_SRC))
DRONECAN_HEADERS := $(wildcard runtime/dronecan/*.h $(GEN)/landd_dronecan.h)
DRONECAN_TEST_SRC := $(sort $(wildcard tests/dronecan/test_*.c))
DRONECAN_TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(DRONECAN_TEST_SRC))
# Payloads and frames over stdin/stdout in batches, for the pytest.
DRONECAN_HARNESS := $(BUILD)/tests/dronecan_harness
# The node's DroneCAN outputs and services, frames in and out (tests/dronecan/test_services.py).
DRONECAN_NODE_HARNESS := $(BUILD)/tests/dronecan_node_harness
.PHONY: test-dronecan
# Random messages per bound type and direction: issue 22's 100 000. dronecan's pure-Python
# packing and field reads (0.5 ms a RawIMU, 0.4 ms a Fix2, 0.1 ms or less the others, on a
# free core) are most of the time, about 130 CPU-seconds in all, spread over every core.
DRONECAN_SAMPLES ?= 100000

$(BUILD)/runtime/dronecan/%.o: runtime/dronecan/%.c $(HEADERS) $(DRONECAN_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(DRONECAN_CFLAGS) -c $< -o $@

$(BUILD)/tests/dronecan/%: tests/dronecan/%.c $(DRONECAN_OBJ) $(BUILD)/liblandd.a $(DRONECAN_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(DRONECAN_CFLAGS) $< $(DRONECAN_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

$(DRONECAN_HARNESS): tests/dronecan/harness.c $(DRONECAN_OBJ) $(BUILD)/liblandd.a $(DRONECAN_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(DRONECAN_CFLAGS) $< $(DRONECAN_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

$(DRONECAN_NODE_HARNESS): tests/dronecan/node_harness.c $(PNODE_OBJ) $(BUILD)/liblandd.a $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(DRONECAN_CFLAGS) -Iruntime/node $< $(PNODE_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

# make test-unit runs the transport's cmocka tests with the others.
UNIT_BIN += $(DRONECAN_TEST_BIN)
unit: $(DRONECAN_TEST_BIN)

test-dronecan: $(DRONECAN_TEST_BIN) $(DRONECAN_HARNESS) $(DRONECAN_NODE_HARNESS) $(BUILD)/replay ## DroneCAN: the transport's cmocka tests, and the generated codecs and transport byte for byte against the dronecan package
	@tests/run-binaries $(DRONECAN_TEST_BIN)
	DRONECAN_SAMPLES=$(DRONECAN_SAMPLES) DRONECAN_HARNESS=$(DRONECAN_HARNESS) DRONECAN_NODE_HARNESS=$(DRONECAN_NODE_HARNESS) LANDD_REPLAY=$(BUILD)/replay $(PYTHON) -m pytest -q tests/dronecan
