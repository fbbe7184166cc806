# The portable core and the generated tables (runtime/core/, gen/): the library, its
# cmocka tests (tests/core/) and the model check; the Cortex-M4 build is in mk/portable.mk.
CORE_SRC := runtime/core/landd.c runtime/core/landd_codec.c runtime/core/landd_e2e.c
# gen/landd_dronecan.c (the DroneCAN codecs, float only) is part of the library: the node's
# intake (runtime/node/node_dronecan.c) decodes with it, on the M4 too.
GEN_SRC := $(filter-out $(foreach v,$(OMITTED),$(GEN)/landd_vehicle_$(v).c),$(sort $(wildcard $(GEN)/*.c)))
LIB_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(CORE_SRC) $(GEN_SRC))
HEADERS := $(wildcard runtime/core/*.h $(GEN)/*.h)

CORE_TEST_SRC := $(sort $(wildcard tests/core/test_*.c))
CORE_TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(CORE_TEST_SRC))
SCENARIO := tests/core/scenario.c
.PHONY: lib verify

lib: $(BUILD)/liblandd.a ## the core and the tables as build/liblandd.a

$(BUILD)/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(BUILD)/liblandd.a: $(LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/tests/core/%: tests/core/%.c $(SCENARIO) tests/core/scenario.h $(BUILD)/liblandd.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Itests/core $< $(SCENARIO) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

# Model check of every vehicle's state machine (gen/landd_*.pml, spin): the disarm and
# state-chain properties hold for every behaviour of the abstracted detector.
verify: ## spin model check of every vehicle's state machine
	scripts/verify
