# The portable core and the generated tables (runtime/core/, gen/): the library, its
# cmocka tests (tests/core/) and the model check; the Cortex-M4 build is in mk/portable.mk.
CORE_SRC := runtime/core/landd.c runtime/core/landd_codec.c runtime/core/landd_e2e.c runtime/core/landd_cmac.c
# The DroneCAN codecs (gen/landd_dronecan.c) are not part of the library, the node or the
# firmware yet: they build with the DroneCAN transport (mk/dronecan.mk) until the node's intake
# uses them. They still compute in double (as the byte-exact test's reference does), which the
# M4 build's no-double gate (make cross) would refuse: they move to float when they join the node.
DRONECAN_GEN_SRC := $(GEN)/landd_dronecan.c
GEN_SRC := $(filter-out $(DRONECAN_GEN_SRC) $(foreach v,$(OMITTED),$(GEN)/landd_vehicle_$(v).c),$(sort $(wildcard $(GEN)/*.c)))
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
