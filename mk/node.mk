# The portable node (runtime/node/: no OS calls, the same on Linux and a microcontroller),
# built with the library's flags, and its cmocka tests (tests/node/). The DroneCAN transport
# (runtime/dronecan/) is part of it: the node's DroneCAN intake (node_dc.c) uses it.
PNODE_SRC := $(sort $(wildcard runtime/node/*.c runtime/dronecan/*.c))
PNODE_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(PNODE_SRC))
PNODE_HEADERS := $(wildcard runtime/node/*.h runtime/dronecan/*.h)
NODE_TEST_SRC := $(sort $(wildcard tests/node/test_*.c))
NODE_TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(NODE_TEST_SRC))

$(BUILD)/runtime/node/%.o: runtime/node/%.c $(HEADERS) $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(BUILD)/tests/node/%: tests/node/%.c $(PNODE_OBJ) $(SCENARIO) $(BUILD)/liblandd.a $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Itests/core $< $(PNODE_OBJ) $(SCENARIO) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@
