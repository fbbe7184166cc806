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

# landd's outputs secured (docs/security.md, the worked example): the shipped spec secures
# none, so a copy with the example's one line per frame (tests/secoc/make_spec.py) gets its
# own gen/ and node in $(SECOUT_DIR); tests/vcan/test_secure_out.py flies that node and
# verifies its frames with landtools.secure.OutputVerifier.
SECOUT_DIR := $(BUILD)/secout
SECOUT_FROM ?= spec
.PHONY: secout-gen secout-node

secout-gen: ## the spec with land_state and disarm secured (docs/security.md) and its gen/ in build/secout
	$(PYTHON) tests/secoc/make_spec.py $(SECOUT_FROM) $(SECOUT_DIR)/spec
	$(PYTHON) -m generator --spec $(SECOUT_DIR)/spec --out $(SECOUT_DIR)/gen

secout-node: secout-gen ## the node built against it (build/secout/build/landd)
	$(MAKE) --no-print-directory GEN=$(SECOUT_DIR)/gen BUILD=$(SECOUT_DIR)/build node
