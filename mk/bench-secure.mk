# --- bench-secure --- figure 7, the secured sets' cost (bench/secure/, bench/README.md, issue 24)
# `make bench-secure` builds the host program, the QEMU image and the firmware without the
# secured sets' code, then runs bench/secure/run, which prints its table and writes its
# section of bench/RESULTS.md; bench/run runs the same section in `make bench`.
BSEC_HOST := $(BENCH_BIN)/secure_bench
BSEC_ELF := $(BM4)/secure.elf
# The build without the secure code: the spec without param_protocol.secure, its gen/, and
# the mc firmware built from it with FW_SECURE=0 (LANDD_SECURE_SETS=0, param_secure.h).
BSEC_NOSEC := $(BM4)/nosec
BSEC_FW_NOSEC := $(BSEC_NOSEC)/build/firmware/landd-fw.elf
BSEC_GEN_DEPS := $(wildcard spec/*.yaml spec/*/*.yaml generator/*.py generator/templates/*)
.PHONY: bench-secure bench-secure-bins FORCE_BSEC_FW_NOSEC

$(BSEC_HOST): bench/secure/secure_bench.c bench/secure/secure_cases.c bench/secure/secure_cases.h $(PNODE_OBJ) $(BUILD)/liblandd.a $(HEADERS) $(PNODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Ibench/secure bench/secure/secure_bench.c bench/secure/secure_cases.c $(PNODE_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

$(BSEC_ELF): $(BM4)/obj/bench/secure/secure_m4.o $(BM4)/obj/bench/secure/secure_cases.o $(BM4_RT_OBJ) $(BM4_TIMING_OBJ) $(BM4_LIB_OBJ) $(BM4_LD)
	$(BM4_CC) $(BM4_LDFLAGS) -Wl,-Map=$(@:.elf=.map) $(filter %.o,$^) -lm -o $@

$(BSEC_NOSEC)/gen/landd_param_proto.h: bench/secure/spec_without_secure.py $(BSEC_GEN_DEPS)
	$(PYTHON) bench/secure/spec_without_secure.py spec $(BSEC_NOSEC)/spec
	$(PYTHON) -m generator --spec $(BSEC_NOSEC)/spec --out $(BSEC_NOSEC)/gen

$(BSEC_FW_NOSEC): $(BSEC_NOSEC)/gen/landd_param_proto.h FORCE_BSEC_FW_NOSEC
	$(MAKE) --no-print-directory BUILD=$(BSEC_NOSEC)/build GEN=$(BSEC_NOSEC)/gen VEHICLES=mc FW_SECURE=0 $@
FORCE_BSEC_FW_NOSEC:

bench-secure-bins: $(BSEC_HOST) $(BSEC_ELF) $(BM4_FW_MC) $(BSEC_FW_NOSEC)

bench-secure: bench-secure-bins ## figure 7: CMAC cost per secured frame (M4 in QEMU, host in callgrind), flash added, bus load
	$(PYTHON) bench/secure/run
# --- end of bench-secure ---
