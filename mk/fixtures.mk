# Machinery tests on a fixture spec of their own (tests/fixtures/spec-machinery/README.md):
# test_inputs and test_node fly a multicopter and name its signals and frames, so they are
# built against that frozen spec, not spec/, and a user's edit of spec/ cannot fail them.
# Its gen/ and its build (library, node objects, the two binaries) live in FIXTURE_DIR.
FIXTURE_SPEC := tests/fixtures/spec-machinery
FIXTURE_DIR := $(BUILD)/fixtures/spec-machinery
FIXTURE_TESTS := tests/core/test_inputs tests/node/test_node
FIXTURE_BIN := $(patsubst %,$(FIXTURE_DIR)/build/%,$(FIXTURE_TESTS))
FIXTURE_MAKE = $(MAKE) --no-print-directory GEN=$(FIXTURE_DIR)/gen BUILD=$(FIXTURE_DIR)/build
.PHONY: fixture-gen FORCE_FIXTURE

fixture-gen: $(FIXTURE_DIR)/gen.stamp ## the machinery tests' fixture spec generated into build/fixtures

$(FIXTURE_DIR)/gen.stamp: $(shell find $(FIXTURE_SPEC) -name '*.yaml') $(wildcard generator/*.py generator/templates/*)
	@mkdir -p $(FIXTURE_DIR)
	$(PYTHON) -m generator --spec $(FIXTURE_SPEC) --out $(FIXTURE_DIR)/gen
	@touch $@

# One sub-make builds both binaries (two would race on the fixture's library under -j);
# it is incremental, so FORCE_FIXTURE only makes it look.
$(FIXTURE_DIR)/unit.stamp: $(FIXTURE_DIR)/gen.stamp FORCE_FIXTURE
	+$(FIXTURE_MAKE) $(FIXTURE_BIN)
	@touch $@

$(FIXTURE_BIN): $(FIXTURE_DIR)/unit.stamp ;
