# --- firmware --- the landd node on QEMU's mps2-an386 (Cortex-M4F): firmware/, firmware/README.md
# `make firmware` builds the ELF image (sizes printed), its replay front end build/firmware/replay
# (same arguments as build/replay; feeds a candump log to the image in QEMU) and the host
# half it runs (replay-prep). `make test-firmware` runs the host tests of the pure parts
# (SLCAN, flash store; cmocka), then the QEMU tests (equivalence with build/replay, bad SLCAN
# input, persistence, watchdog). qemu-system-arm comes from scripts/install-deps (its `firmware` list): without
# it the QEMU tests fail, they never skip. The live real-time tests are test-firmware-live
# (mk/firmware-live.mk), not here: ~3.5 min more.
FW_BUILD := $(BUILD)/firmware
# Two images from the same sources: landd-fw.elf, the flight image, and landd-fw-test.elf,
# with the test hooks (LANDD_FW_TEST_HOOKS: "!X" reset, "!T" power cut, "!H" hang, replay
# mode) that the QEMU tests and build/firmware/replay use. The flight image refuses each hook.
FW_ELF := $(FW_BUILD)/landd-fw.elf
FW_TEST_ELF := $(FW_BUILD)/landd-fw-test.elf
FW_CROSS_CC ?= $(CROSS_CC)
FW_ARCH := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
FW_INC = -Iruntime/core -I$(GEN) -Iruntime/node -Iruntime/dronecan -Ifirmware
# make cross's gates: -Wdouble-promotion here, no double helper in the ELFs (below).
FW_CFLAGS = $(STRICT) -Wdouble-promotion $(VEHICLE_DEFS) $(FW_ARCH) -Os -g -fno-math-errno -ffunction-sections \
            -fdata-sections $(FW_INC)
# The emulated flash's program unit (firmware/flash_emul.h): 1, 8 (the default) or 16.
FW_FLASH_UNIT ?= 8
FW_CFLAGS += -DFLASH_EMUL_PROGRAM_UNIT=$(FW_FLASH_UNIT)u
# Secured parameter sets (docs/security.md): 1, the images secure them and the spec must
# say so; 0, their code is left out, allowed only from a spec without param_protocol.secure
# (runtime/node/param_secure.h's #error either way: an edited spec never changes it silently).
FW_SECURE ?= 1
FW_CFLAGS += -DLANDD_SECURE_SETS=$(FW_SECURE)
# The DroneCAN node ID (firmware/README.md "DroneCAN"): 0, the default, is the classic node;
# 1..127 makes every image a DroneCAN node with that ID (`make firmware FW_NODE_ID=42`).
FW_NODE_ID ?= 0
FW_CFLAGS += -DLANDD_FW_NODE_ID=$(FW_NODE_ID)u
# More definitions for a variant's images (secout-fw below).
FW_EXTRA_CFLAGS ?=
FW_CFLAGS += $(FW_EXTRA_CFLAGS)
FW_LDFLAGS = $(FW_ARCH) --specs=nano.specs -nostartfiles -Wl,--gc-sections -T firmware/mps2_an386.ld
FW_NODE_SRC := $(sort $(wildcard runtime/node/*.c runtime/dronecan/*.c))
# Test-only sources: in the test image only (and outside the MISRA gate: scripts/lint).
FW_TEST_ONLY_SRC := firmware/replay_source.c
FW_OWN_SRC := $(filter-out $(FW_TEST_ONLY_SRC),$(sort $(wildcard firmware/*.c)))
FW_SHARED_OBJ := $(patsubst %.c,$(FW_BUILD)/obj/%.o,$(FW_NODE_SRC) $(CORE_SRC) $(GEN_SRC))
FW_OBJ := $(patsubst %.c,$(FW_BUILD)/obj/%.o,$(FW_OWN_SRC)) $(FW_SHARED_OBJ)
FW_TEST_OBJ := $(patsubst %.c,$(FW_BUILD)/obj-test/%.o,$(FW_OWN_SRC) $(FW_TEST_ONLY_SRC)) $(FW_SHARED_OBJ)
FW_HEADERS := $(HEADERS) $(wildcard runtime/node/*.h runtime/dronecan/*.h firmware/*.h)
FW_HOST_TESTS := $(patsubst tests/firmware/%.c,$(BUILD)/tests/firmware/%,$(sort $(wildcard tests/firmware/test_*.c)))
.PHONY: firmware firmware-images test-firmware-host test-firmware

$(FW_BUILD)/obj/%.o: %.c $(FW_HEADERS)
	@mkdir -p $(dir $@)
	$(FW_CROSS_CC) $(FW_CFLAGS) -DLANDD_FW_TEST_HOOKS=0 -c $< -o $@

$(FW_BUILD)/obj-test/%.o: %.c $(FW_HEADERS)
	@mkdir -p $(dir $@)
	$(FW_CROSS_CC) $(FW_CFLAGS) -DLANDD_FW_TEST_HOOKS=1 -c $< -o $@

$(FW_ELF): $(FW_OBJ) firmware/mps2_an386.ld
	$(FW_CROSS_CC) $(FW_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(FW_OBJ) -lm -o $@

$(FW_TEST_ELF): $(FW_TEST_OBJ) firmware/mps2_an386.ld
	$(FW_CROSS_CC) $(FW_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(FW_TEST_OBJ) -lm -o $@

# The test image with the other program units (1: STM32F4, 16: H7) for the QEMU torn-save
# tests: only the emulated flash driver depends on the unit (flash_store.c reads it from the
# driver), so only it is compiled again.
FW_EXTRA_UNITS := 1 16
FW_TEST_UNIT_ELFS := $(foreach u,$(FW_EXTRA_UNITS),$(FW_BUILD)/landd-fw-test-unit$(u).elf)
FW_TEST_OBJ_NO_FLASH := $(filter-out %/flash_emul.o,$(FW_TEST_OBJ))
.SECONDARY: $(foreach u,$(FW_EXTRA_UNITS),$(FW_BUILD)/obj-test-unit$(u)/firmware/flash_emul.o)
$(FW_BUILD)/obj-test-unit%/firmware/flash_emul.o: firmware/flash_emul.c $(FW_HEADERS)
	@mkdir -p $(dir $@)
	$(FW_CROSS_CC) $(FW_CFLAGS) -DLANDD_FW_TEST_HOOKS=1 -UFLASH_EMUL_PROGRAM_UNIT -DFLASH_EMUL_PROGRAM_UNIT=$*u -c $< -o $@

$(FW_BUILD)/landd-fw-test-unit%.elf: $(FW_TEST_OBJ_NO_FLASH) $(FW_BUILD)/obj-test-unit%/firmware/flash_emul.o firmware/mps2_an386.ld
	$(FW_CROSS_CC) $(FW_LDFLAGS) $(filter %.o,$^) -lm -o $@

# The test image as DroneCAN node FW_TEST_NODE_ID, for the DroneCAN live test
# (tests/firmware/test_live_dronecan.py): only main.c reads the node ID, so only it is
# compiled again.
FW_TEST_NODE_ID := 42
FW_TEST_DC_ELF := $(FW_BUILD)/landd-fw-test-dc.elf
FW_TEST_OBJ_NO_MAIN := $(filter-out %/firmware/main.o,$(FW_TEST_OBJ))
$(FW_BUILD)/obj-test-dc/firmware/main.o: firmware/main.c $(FW_HEADERS)
	@mkdir -p $(dir $@)
	$(FW_CROSS_CC) $(FW_CFLAGS) -DLANDD_FW_TEST_HOOKS=1 -ULANDD_FW_NODE_ID -DLANDD_FW_NODE_ID=$(FW_TEST_NODE_ID)u -c $< -o $@

$(FW_TEST_DC_ELF): $(FW_TEST_OBJ_NO_MAIN) $(FW_BUILD)/obj-test-dc/firmware/main.o firmware/mps2_an386.ld
	$(FW_CROSS_CC) $(FW_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o,$^) -lm -o $@

# The test image built from the worked example's spec (land_state and disarm secured,
# make secout-gen) for the QEMU test of the secured outputs' freshness across resets and
# power cuts (tests/firmware/test_qemu_secure.py). Its freshness block is 4
# (PARAM_SECURE_TX_BLOCK; every other image's is 64) so that the test sees reserves saved
# ahead, and cuts one, within seconds of land_state's 1 Hz.
FW_SECOUT_ELF = $(SECOUT_DIR)/build/firmware/landd-fw-test.elf
.PHONY: secout-fw
secout-fw: secout-gen ## the test firmware built from that spec (build/secout/build/firmware/landd-fw-test.elf)
	$(MAKE) --no-print-directory GEN=$(SECOUT_DIR)/gen BUILD=$(SECOUT_DIR)/build \
	    FW_EXTRA_CFLAGS=-DPARAM_SECURE_TX_BLOCK=4u $(FW_SECOUT_ELF)

# The replay front end (Python, over landtools/fwqemu.py) and its host half: the
# command line through cli_configure and the logs through tools/candump_file.c, the code
# build/replay runs, into the SLCAN stream the firmware reads (firmware/host/replay_prep.c).
FW_PREP_OBJ := $(HOST_OBJ) $(BUILD)/runtime/node/param_blob.o $(BUILD)/runtime/node/landd_hex.o
$(FW_BUILD)/replay-prep: firmware/host/replay_prep.c firmware/slcan.c tools/candump_line.c tools/candump_file.c $(FW_PREP_OBJ) \
                         $(BUILD)/liblandd.a $(FW_HEADERS) tools/candump_line.h tools/candump_file.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/host -Iruntime/node -Ifirmware -Itools $< firmware/slcan.c tools/candump_line.c tools/candump_file.c \
	    $(FW_PREP_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

# A launcher that runs firmware/host/replay.py (copied beside the images it finds by its own
# place) with this clone's landtools first on PYTHONPATH, whatever is installed elsewhere.
$(FW_BUILD)/replay: firmware/host/replay.py
	@mkdir -p $(dir $@)
	cp $< $(FW_BUILD)/replay.py
	printf '#!/bin/sh\n# made by make firmware: the replay front end with its clone'"'"'s landtools\nPYTHONPATH="%s$${PYTHONPATH:+:$$PYTHONPATH}" exec "%s" "%s" "$$@"\n' \
	    "$(CURDIR)" "$$(command -v $(PYTHON))" "$(abspath $(FW_BUILD))/replay.py" > $@.tmp
	chmod +x $@.tmp
	mv $@.tmp $@

firmware: ## the firmware images (flight, test) for QEMU mps2-an386 and the replay front end (sizes printed)
	@scripts/install-deps cross
	$(MAKE) --no-print-directory firmware-images $(FW_BUILD)/replay $(FW_BUILD)/replay-prep

firmware-images: $(FW_ELF) $(FW_TEST_ELF) $(FW_TEST_UNIT_ELFS) $(FW_TEST_DC_ELF)
	NM=$(CROSS_NM) scripts/cross/check-no-double $(FW_ELF) $(FW_TEST_ELF) $(FW_TEST_UNIT_ELFS) $(FW_TEST_DC_ELF)
	$(CROSS_SIZE) $(FW_ELF) $(FW_TEST_ELF) $(FW_TEST_DC_ELF)

# Host tests of the pure parts: the same sources the image is built from.
$(BUILD)/tests/firmware/test_%: tests/firmware/test_%.c firmware/%.c runtime/node/landd_hex.c $(FW_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(STRICT) $(OPT) -Iruntime/node -Ifirmware $< firmware/$*.c runtime/node/landd_hex.c -lcmocka -o $@

# Both stores' tests run on the one fake flash.
$(BUILD)/tests/firmware/test_flash_store $(BUILD)/tests/firmware/test_key_slot: tests/firmware/fake_flash.h

# The key slot's test runs param_secure over it: the node's code, with its headers from gen/.
$(BUILD)/tests/firmware/test_key_slot: tests/firmware/test_key_slot.c firmware/key_slot.c firmware/flash_store.c \
                                       $(BUILD)/runtime/node/param_secure.o $(BUILD)/runtime/node/param_blob.o \
                                       $(BUILD)/liblandd.a $(FW_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Ifirmware $< firmware/key_slot.c firmware/flash_store.c $(BUILD)/runtime/node/param_secure.o \
	    $(BUILD)/runtime/node/param_blob.o $(BUILD)/liblandd.a $(LDLIBS_ALL) -lcmocka -o $@

test-firmware-host: $(FW_HOST_TESTS) ## host tests of the firmware's SLCAN, flash store and key slot (cmocka)
	@tests/run-binaries $(FW_HOST_TESTS)

# The QEMU tests here run with -icount (the guest's time is its instruction count), so a
# loaded machine slows them and changes nothing they check: make test runs them beside the
# VM. Those that run against the host's clock are marked realtime and run in
# test-firmware-live.
test-firmware: ## firmware: host tests, then equivalence, bad input, watchdog, persistence in QEMU (-icount)
	@scripts/install-deps firmware
	$(MAKE) --no-print-directory test-firmware-host
	$(MAKE) --no-print-directory firmware secout-fw $(REPLAY_BIN)
	PYTHONPATH=$(CURDIR) BUILD=$(abspath $(BUILD)) LOGS=$(abspath $(LOGS)) $(PYTHON) -m pytest -q -rs tests/firmware \
	    -m "not realtime"
# --- end of firmware ---
