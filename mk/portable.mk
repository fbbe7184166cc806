# --- portable --- (issue 17: landd on a microcontroller; docs/porting.md)
# Included after mk/core.mk and mk/node.mk: it uses CORE_SRC, GEN_SRC, HEADERS (core),
# PNODE_SRC, PNODE_OBJ, PNODE_HEADERS (node), STRICT, VEHICLE_DEFS, ALL_VEHICLES (Makefile).
#
# cross       the core, the tables of VEHICLES and runtime/node for a Cortex-M4F, with
#             -Wdouble-promotion -Werror; sizes per object; no object has mutable static
#             state; and a bare-metal link of core + CROSS_LINK_VEHICLES + node holds no
#             double-precision helper. Needs only `scripts/install-deps cross`.
# test-cxx    every public header compiled as C++17 and linked against the C objects.
# test-cmake  the CMake build (CMakeLists.txt) with the host compiler and the arm toolchain
#             file, from the committed gen/ and with the generator run from a spec copy.
CROSS_CC ?= arm-none-eabi-gcc
CROSS_NM ?= arm-none-eabi-nm
CROSS_SIZE ?= arm-none-eabi-size
CROSS_ARCH := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
CROSS_FLAGS = $(STRICT) -Wdouble-promotion $(CROSS_ARCH) -Os -fno-math-errno -ffunction-sections -fdata-sections \
              -Iruntime/core -Iruntime/node -Iruntime/dronecan -I$(GEN)
CROSS_OBJ := $(patsubst %.c,$(BUILD)/cross/%.o,$(CORE_SRC) $(GEN_SRC) $(PNODE_SRC))

$(BUILD)/cross/%.o: %.c $(HEADERS) $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CROSS_CC) $(CROSS_FLAGS) $(VEHICLE_DEFS) -c $< -o $@

# The link check: one vehicle's tables (the others omitted), so its figures are what a
# firmware for that vehicle carries: mc, or the vehicles of a VEHICLES= that names fewer
# than all. Its own objects: the omissions change landd_spec.c.
CROSS_LINK_VEHICLES ?= $(if $(filter-out $(VEHICLES),$(ALL_VEHICLES)),$(VEHICLES),mc)
# One folder per vehicle list, so that a build for other vehicles never links stale objects.
CROSS_EMPTY :=
CROSS_LINK_DIR := $(BUILD)/cross-link/$(subst $(CROSS_EMPTY) $(CROSS_EMPTY),+,$(strip $(CROSS_LINK_VEHICLES)))
CROSS_LINK_OMIT := $(filter-out $(CROSS_LINK_VEHICLES),$(ALL_VEHICLES))
CROSS_LINK_DEFS := $(foreach v,$(CROSS_LINK_OMIT),-DLANDD_OMIT_VEHICLE_$(shell echo $(v) | tr a-z A-Z))
CROSS_LINK_SRC := $(CORE_SRC) $(PNODE_SRC) tests/cross/link_check.c \
                  $(filter-out $(foreach v,$(CROSS_LINK_OMIT),$(GEN)/landd_vehicle_$(v).c),$(sort $(wildcard $(GEN)/*.c)))
CROSS_LINK_OBJ := $(patsubst %.c,$(CROSS_LINK_DIR)/%.o,$(CROSS_LINK_SRC))
CROSS_ELF := $(CROSS_LINK_DIR)/landd-link-check.elf

$(CROSS_LINK_DIR)/%.o: %.c $(HEADERS) $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CROSS_CC) $(CROSS_FLAGS) $(CROSS_LINK_DEFS) -c $< -o $@

# Never run: -nostartfiles and main as the entry; nano/nosys give memcpy and memset only.
$(CROSS_ELF): $(CROSS_LINK_OBJ)
	$(CROSS_CC) $(CROSS_ARCH) -Os --specs=nano.specs --specs=nosys.specs -nostartfiles -Wl,-e,main \
	    -Wl,--gc-sections -Wl,-Map,$(CROSS_LINK_DIR)/landd-link-check.map $^ -lm -o $@

# The two checks must still catch what they are for: each is run on an object that has it.
CROSS_BAD_OBJ := $(BUILD)/cross/selftest/bad_double.o $(BUILD)/cross/selftest/bad_static.o
$(BUILD)/cross/selftest/%.o: tests/cross/%.c
	@mkdir -p $(dir $@)
	$(CROSS_CC) $(CROSS_FLAGS) -c $< -o $@

.PHONY: cross cross-build cross-selftest cross-sources test-cxx test-cmake
# What `make cross` compiles, one source a line (bench/run sizes these and only these: the
# selftest objects under build/cross are the checks' bad examples, not part of landd).
cross-sources:
	@printf '%s\n' $(CORE_SRC) $(GEN_SRC) $(PNODE_SRC)

cross: ## Cortex-M4F build of core, tables and node: sizes, no double helper, no static state
	scripts/install-deps cross
	$(MAKE) --no-print-directory cross-build

cross-selftest: $(CROSS_BAD_OBJ)
	@if NM=$(CROSS_NM) scripts/cross/check-no-double $(BUILD)/cross/selftest/bad_double.o >/dev/null 2>&1; then \
	    echo "cross: check-no-double missed tests/cross/bad_double.c" >&2; exit 1; fi
	@if NM=$(CROSS_NM) scripts/cross/check-no-static $(BUILD)/cross/selftest/bad_static.o >/dev/null 2>&1; then \
	    echo "cross: check-no-static missed tests/cross/bad_static.c" >&2; exit 1; fi
	@echo "cross: both checks catch their bad example"

cross-build: $(CROSS_OBJ) $(CROSS_ELF) cross-selftest $(if $(filter-out mc,$(CROSS_LINK_VEHICLES)),,porting-figures-selftest)
	$(CROSS_SIZE) -t $(CROSS_OBJ)
	NM=$(CROSS_NM) scripts/cross/check-no-static $(CROSS_OBJ)
	NM=$(CROSS_NM) scripts/cross/check-no-double $(CROSS_OBJ) $(CROSS_ELF)
	$(CROSS_SIZE) $(CROSS_ELF)
	@echo "cross: link check of core + $(CROSS_LINK_VEHICLES) + node, by part (bytes):"
	@$(PYTHON) scripts/cross/size-report $(CROSS_LINK_DIR)/landd-link-check.map
	$(if $(filter mc,$(CROSS_LINK_VEHICLES)),$(if $(filter-out mc,$(CROSS_LINK_VEHICLES)),,$(PORTING_FIGURES) --check docs/porting.md $(CROSS_LINK_DIR)))

# docs/porting.md's figures (vehicles and their -DLANDD_OMIT_* flags, the library functions
# linked, sizes) from the link check of core + mc + node: written by make porting-figures,
# checked by make cross (above), which fails when the doc and the build differ. The check
# first proves on a copy of the doc with one figure changed that it catches a drift.
PORTING_FIGURES = NM=$(CROSS_NM) CC=$(CROSS_CC) GEN=$(GEN) $(PYTHON) scripts/cross/porting-figures
.PHONY: porting-figures porting-figures-selftest
porting-figures: $(BUILD)/cross-link/mc/landd-link-check.elf ## write docs/porting.md's figures (flags, libraries, sizes) from make cross's link check
	$(PORTING_FIGURES) docs/porting.md $(BUILD)/cross-link/mc

porting-figures-selftest: $(CROSS_ELF)
	@mkdir -p $(BUILD)/cross/selftest
	@sed 's/`node_loop_t` is [0-9]* bytes/`node_loop_t` is 1 bytes/' docs/porting.md > $(BUILD)/cross/selftest/porting.md
	@if $(PORTING_FIGURES) --check $(BUILD)/cross/selftest/porting.md $(CROSS_LINK_DIR) >/dev/null 2>&1; then \
	    echo "cross: porting-figures --check missed a changed node_loop_t size" >&2; exit 1; fi
	@echo "cross: porting-figures --check catches a drifted figure"

# The C++ check: built with the host C++ compiler (make's CXX, g++) against the host objects
# of the C build.
CXX_CHECK := $(BUILD)/tests/cxx/headers
CXX_CHECK_HEADERS := $(sort $(notdir $(wildcard runtime/core/*.h runtime/node/*.h runtime/dronecan/*.h $(GEN)/*.h)))
$(CXX_CHECK): tests/cxx/headers.cpp $(PNODE_OBJ) $(BUILD)/liblandd.a $(HEADERS) $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CXX) -std=c++17 -Wall -Wextra -Werror -pedantic $(VEHICLE_DEFS) -Iruntime/core -Iruntime/node -Iruntime/dronecan -I$(GEN) \
	    $< $(PNODE_OBJ) $(BUILD)/liblandd.a -lm -o $@

test-cxx: $(CXX_CHECK) ## every public header compiled as C++17 and linked against the C objects
	@missing=$$(for h in $(CXX_CHECK_HEADERS); do grep -q "^#include \"$$h\"" tests/cxx/headers.cpp || echo $$h; done); \
	if [ -n "$$missing" ]; then echo "test-cxx: tests/cxx/headers.cpp does not include: $$missing" >&2; exit 1; fi
	$(CXX_CHECK)

# The CMake build (CMakeLists.txt, cmake/arm-none-eabi.cmake) as an integrator uses it:
# host, one vehicle, the arm toolchain file, and the generator run at build time.
test-cmake: ## the CMake build (landd::core, landd::node): host, one vehicle, arm toolchain, generated
	scripts/install-deps cmake
	tests/cmake/run $(abspath $(BUILD))/cmake
