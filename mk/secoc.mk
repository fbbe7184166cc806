# Secured frames (issue 24, docs/security.md): the portable AES-128-CMAC
# (runtime/core/landd_cmac.c; its cmocka vectors are tests/core/test_cmac.c, in make
# test-unit) compared with the `cryptography` package on random inputs (tests/secoc/).
CMAC_HARNESS := $(BUILD)/tests/cmac_harness
CMAC_SAMPLES ?= 5000
.PHONY: test-secoc

$(CMAC_HARNESS): tests/secoc/cmac_harness.c $(BUILD)/liblandd.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) $< $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

# The node's side for landtools' signing (tests/secoc/test_landtools_key.py): the node loop
# with the Linux key store.
SECURE_HARNESS := $(BUILD)/tests/secure_node_harness
$(SECURE_HARNESS): tests/secoc/secure_node_harness.c $(LINUX_TEST_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS) $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(NODE_CFLAGS) $< $(LINUX_TEST_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

test-secoc: $(CMAC_HARNESS) $(SECURE_HARNESS) $(BUILD)/landd ## secured frames: AES-128-CMAC against the cryptography package, and the secured parameter protocol's tools
	CMAC_SAMPLES=$(CMAC_SAMPLES) CMAC_HARNESS=$(CMAC_HARNESS) SECURE_HARNESS=$(SECURE_HARNESS) $(PYTHON) -m pytest -q tests/secoc
