# The portable core and the generated tables (runtime/core/, gen/): the library, its
# cmocka tests (tests/core/), the Cortex-M4 build and the model check.
CORE_SRC := runtime/core/landd.c runtime/core/landd_codec.c runtime/core/landd_e2e.c
GEN_SRC := $(filter-out $(foreach v,$(OMITTED),$(GEN)/landd_vehicle_$(v).c),$(sort $(wildcard $(GEN)/*.c)))
LIB_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(CORE_SRC) $(GEN_SRC))
HEADERS := $(wildcard runtime/core/*.h $(GEN)/*.h)

CORE_TEST_SRC := $(sort $(wildcard tests/core/test_*.c))
CORE_TEST_BIN := $(patsubst tests/%.c,$(BUILD)/tests/%,$(CORE_TEST_SRC))
SCENARIO := tests/core/scenario.c
.PHONY: lib cross verify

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

# Cortex-M4 build of the portable core and tables: proves it needs no OS and reports its size.
CROSS_CC ?= arm-none-eabi-gcc
CROSS_FLAGS = $(STRICT) $(VEHICLE_DEFS) -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os -fno-math-errno \
               -ffunction-sections -fdata-sections -Iruntime/core -Igen
CROSS_OBJ := $(patsubst %.c,$(BUILD)/cross/%.o,$(CORE_SRC) $(GEN_SRC))

$(BUILD)/cross/%.o: %.c $(HEADERS)
	@mkdir -p $(dir $@)
	$(CROSS_CC) $(CROSS_FLAGS) -c $< -o $@

cross: deps $(CROSS_OBJ) ## Cortex-M4 build of the core and tables, with sizes
	arm-none-eabi-size -t $(CROSS_OBJ)

# Model check of every vehicle's state machine (gen/landd_*.pml, spin): the disarm and
# state-chain properties hold for every behaviour of the abstracted detector.
verify: ## spin model check of every vehicle's state machine
	scripts/verify
