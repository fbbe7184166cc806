# Secured frames (issue 24, docs/security.md): the portable AES-128-CMAC
# (runtime/core/landd_cmac.c; its cmocka vectors are tests/core/test_cmac.c, in make
# test-unit) compared with the `cryptography` package on random inputs (tests/secoc/).
CMAC_HARNESS := $(BUILD)/tests/cmac_harness
CMAC_SAMPLES ?= 5000
.PHONY: test-secoc

$(CMAC_HARNESS): tests/secoc/cmac_harness.c $(BUILD)/liblandd.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) $< $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

test-secoc: $(CMAC_HARNESS) ## secured frames: AES-128-CMAC against the cryptography package, and the secured parameter protocol's tools
	CMAC_SAMPLES=$(CMAC_SAMPLES) CMAC_HARNESS=$(CMAC_HARNESS) $(PYTHON) -m pytest -q tests/secoc
