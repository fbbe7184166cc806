# End-to-end protection (docs/e2e.md).
# The shipped spec protects no frame, so the E2E paths are built and tested from a variant
# of it (tests/e2e/make_spec.py): its own gen/ in $(E2E_DIR)/gen, and a node and cmocka
# test built against that in $(E2E_DIR)/build. tests/vcan/test_e2e.py flies that node.
E2E_DIR := $(BUILD)/e2e
# The spec the variant is made from (make test-spec-edit: an edited copy's).
E2E_FROM ?= spec
E2E_BUILD := $(E2E_DIR)/build
E2E_MAKE = $(MAKE) --no-print-directory GEN=$(E2E_DIR)/gen BUILD=$(E2E_BUILD)
.PHONY: e2e-gen e2e-node test-e2e

e2e-gen: ## the E2E variant spec and its gen/ in build/e2e
	$(PYTHON) tests/e2e/make_spec.py $(E2E_FROM) $(E2E_DIR)/spec
	$(PYTHON) -m generator --spec $(E2E_DIR)/spec --out $(E2E_DIR)/gen

e2e-node: e2e-gen ## the node and its cmocka test built against the E2E variant
	$(E2E_MAKE) node $(E2E_BUILD)/tests/test_node_e2e

$(BUILD)/tests/test_node_e2e: tests/e2e/test_node_e2e.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/linux -Iruntime/host $< $(NODE_TEST_OBJ) $(BUILD)/liblandd.a -lcmocka $(LDLIBS_ALL) -o $@

# The cmocka test also under ASan + UBSan, as every unit test is (test-asan).
test-e2e: e2e-node ## the node's E2E path from the variant spec (cmocka, also ASan; pytest)
	@tests/run-binaries $(E2E_BUILD)/tests/test_node_e2e
	$(MAKE) --no-print-directory GEN=$(E2E_DIR)/gen BUILD=$(E2E_DIR)/asan $(SAN_VARS) $(E2E_DIR)/asan/tests/test_node_e2e
	@$(SAN_ENV) tests/run-binaries $(E2E_DIR)/asan/tests/test_node_e2e
	$(PYTHON) -m pytest -q tests/e2e

