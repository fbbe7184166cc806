# --- bench-m4 --- the Cortex-M4 figures on linked images (bench/m4/, bench/README.md, issue 17 §4)
# `make bench-m4` builds the size images and the QEMU step image and runs bench/m4/run, which
# prints its table and writes the M4 section of bench/RESULTS.md; bench/run runs the same
# section in `make bench`. One vehicle (mc), -Os, the firmware's flags, --gc-sections.
BM4 := $(BUILD)/bench/m4
BM4_CC ?= $(CROSS_CC)
BM4_ARCH := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
BM4_OMIT := $(foreach v,$(filter-out mc,$(ALL_VEHICLES)),-DLANDD_OMIT_VEHICLE_$(shell echo $(v) | tr a-z A-Z))
BM4_CFLAGS = $(STRICT) $(BM4_ARCH) -Os -fno-math-errno -ffunction-sections -fdata-sections $(BM4_OMIT) \
             -Iruntime/core -I$(GEN) -Iruntime/node -Iruntime/dronecan -Ibench -Ibench/m4 -Ifirmware
# The firmware's startup and linker script (firmware/), its interrupt handlers stubbed.
BM4_LD := firmware/mps2_an386.ld
BM4_LDFLAGS = $(BM4_ARCH) --specs=nano.specs -nostartfiles -Wl,--gc-sections -T $(BM4_LD)
# Everything a size image may reference: the core, the mc tables, the codecs, the node layer.
BM4_LIB_SRC := $(CORE_SRC) $(GEN)/landd_spec.c $(GEN)/landd_frames.c $(GEN)/landd_vehicle_mc.c $(GEN)/landd_dronecan.c $(sort $(wildcard runtime/node/*.c runtime/dronecan/*.c))
BM4_LIB_OBJ := $(patsubst %.c,$(BM4)/obj/%.o,$(BM4_LIB_SRC))
BM4_RT_OBJ := $(BM4)/obj/firmware/startup.o $(BM4)/obj/bench/m4/fw_stubs.o $(BM4)/obj/bench/m4/semihost.o
# The timed images' SysTick method (bench/m4/systick.h); the size images do not link it.
BM4_TIMING_OBJ := $(BM4)/obj/bench/m4/systick.o
BM4_LEVELS := 0 1 2 3 4 5
BM4_SIZE_ELF := $(foreach l,$(BM4_LEVELS),$(BM4)/size-$(l).elf) $(BM4)/size-direct.elf
# The flights the step image replays (landtools flight scenarios of the multicopter).
BM4_FLIGHTS ?= normal bounce sensor_loss range_out bad_frames
BM4_STEP_ELF := $(BM4)/step.elf
.PHONY: bench-m4 bench-m4-bins

$(BM4)/obj/%.o: %.c $(HEADERS) $(wildcard runtime/node/*.h runtime/dronecan/*.h bench/m4/*.h bench/mc_direct.h firmware/*.h)
	@mkdir -p $(dir $@)
	$(BM4_CC) $(BM4_CFLAGS) -c $< -o $@

$(BM4)/size-%.o: bench/m4/size_main.c $(HEADERS) $(wildcard runtime/node/*.h runtime/dronecan/*.h)
	@mkdir -p $(dir $@)
	$(BM4_CC) $(BM4_CFLAGS) $(if $(filter direct,$*),-DSIZE_DIRECT,-DLEVEL=$*) -c $< -o $@

$(BM4)/size-%.elf: $(BM4)/size-%.o $(BM4_RT_OBJ) $(BM4_LIB_OBJ) $(BM4)/obj/bench/mc_direct.o $(BM4_LD)
	$(BM4_CC) $(BM4_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $< $(BM4_RT_OBJ) $(BM4_LIB_OBJ) \
	    $(if $(filter direct,$*),$(BM4)/obj/bench/mc_direct.o) -lm -o $@

$(BM4)/flights.c: bench/m4/gen_flights.py landtools/flight.py
	@mkdir -p $(dir $@)
	for s in $(BM4_FLIGHTS); do $(PYTHON) -m landtools flight log --scenario $$s > $(BM4)/$$s.log 2>/dev/null || exit 1; done
	$(PYTHON) bench/m4/gen_flights.py $@ $(foreach s,$(BM4_FLIGHTS),$(s)=$(BM4)/$(s).log)

$(BM4)/obj/flights.o: $(BM4)/flights.c bench/m4/flights.h
	@mkdir -p $(dir $@)
	$(BM4_CC) $(BM4_CFLAGS) -c $< -o $@

$(BM4_STEP_ELF): $(BM4)/obj/bench/m4/step_m4.o $(BM4)/obj/bench/mc_direct.o $(BM4)/obj/bench/m4/intake_direct.o $(BM4)/obj/flights.o $(BM4_RT_OBJ) $(BM4_TIMING_OBJ) $(BM4_LIB_OBJ) $(BM4_LD)
	$(BM4_CC) $(BM4_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o,$^) -lm -o $@

# The same replay built to profile the step (bench/m4/step_m4.c BENCH_PROFILE): QEMU's
# exec log of it is attributed to functions by bench/m4/run when the step target is missed.
$(BM4)/profile-step_m4.o: bench/m4/step_m4.c $(HEADERS) $(wildcard runtime/node/*.h runtime/dronecan/*.h bench/m4/*.h bench/mc_direct.h firmware/*.h)
	$(BM4_CC) $(BM4_CFLAGS) -DBENCH_PROFILE -c $< -o $@

$(BM4)/profile.elf: $(BM4)/profile-step_m4.o $(BM4)/obj/bench/mc_direct.o $(BM4)/obj/bench/m4/intake_direct.o $(BM4)/obj/flights.o $(BM4_RT_OBJ) $(BM4_TIMING_OBJ) $(BM4_LIB_OBJ) $(BM4_LD)
	$(BM4_CC) $(BM4_LDFLAGS) $(filter %.o,$^) -lm -o $@

# The firmware row: the firmware image (mk/firmware.mk) as built, and built for the mc
# alone, minus the firmware's startup and vector table with an empty main.
$(BM4)/fw_stubs-empty.o: bench/m4/fw_stubs.c bench/m4/semihost.h firmware/watchdog.h
	@mkdir -p $(dir $@)
	$(BM4_CC) $(BM4_CFLAGS) -DBENCH_FW_EMPTY -c $< -o $@

$(BM4)/fw-empty.elf: $(BM4)/size-0.o $(BM4)/obj/firmware/startup.o $(BM4)/fw_stubs-empty.o $(BM4_LD)
	$(BM4_CC) $(BM4_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o,$^) -o $@

BM4_FW_MC := $(BM4)/fw-mc/firmware/landd-fw.elf
$(BM4_FW_MC): FORCE_BM4_FW_MC
	$(MAKE) --no-print-directory BUILD=$(BM4)/fw-mc VEHICLES=mc $@
.PHONY: FORCE_BM4_FW_MC
FORCE_BM4_FW_MC:

# DroneCAN (issue 22 §7): the per-frame image (bench/m4/dc_m4.c), the same file built for the
# host (callgrind), and the RAM figures' sizeof object (bench/m4/dc_sizeof.c, never linked).
BM4_DC_ELF := $(BM4)/dc.elf
BM4_DC_HOST := $(BM4)/dc_frames_host
$(BM4_DC_ELF): $(BM4)/obj/bench/m4/dc_m4.o $(BM4_RT_OBJ) $(BM4_TIMING_OBJ) $(BM4_LIB_OBJ) $(BM4_LD)
	$(BM4_CC) $(BM4_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o,$^) -lm -o $@

$(BM4_DC_HOST): bench/m4/dc_m4.c $(PNODE_OBJ) $(BUILD)/liblandd.a $(PNODE_HEADERS) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) $< $(PNODE_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

bench-m4-bins: $(BM4_DC_ELF) $(BM4_DC_HOST) $(BM4)/obj/bench/m4/dc_sizeof.o
bench-m4-bins: $(BM4)/fw-empty.elf $(BM4_FW_MC) $(BM4_SIZE_ELF) $(BM4_STEP_ELF) $(BM4)/profile.elf $(FW_ELF)

bench-m4: bench-m4-bins
	$(PYTHON) bench/m4/run
# --- end of bench-m4 ---
