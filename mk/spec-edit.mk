# Editing the spec as its users do (docs/adding-a-sensor.md): the worked example's edits
# (tests/spec_edit/wow_edit.py) applied to a copy of spec/ in $(SPEC_EDIT_DIR)/spec, its
# own gen/ and build, every host cmocka test run against it (the machinery must pass; the
# checks of the shipped detector's behaviour may fail, and are counted apart), and the
# example flown on the offline harness (tests/spec_edit/test_wow.py).
# spec-diff: what an edit changes, for a reviewer (python3 -m generator.spec_diff).
SPEC_EDIT_DIR := $(BUILD)/spec-edit
SPEC_EDIT_MAKE = $(MAKE) --no-print-directory GEN=$(SPEC_EDIT_DIR)/gen BUILD=$(SPEC_EDIT_DIR)/build
REF ?= HEAD
.PHONY: spec-edit-gen test-spec-edit spec-diff

spec-edit-gen: ## the worked example (weight on wheels) applied to a copy of spec/, and its gen/
	$(PYTHON) tests/spec_edit/wow_edit.py spec $(SPEC_EDIT_DIR)/spec
	$(PYTHON) -m generator --spec $(SPEC_EDIT_DIR)/spec --out $(SPEC_EDIT_DIR)/gen

test-spec-edit: spec-edit-gen ## the worked example: machinery tests on the edited spec, then flown offline
	$(SPEC_EDIT_MAKE) unit $(SPEC_EDIT_DIR)/build/replay
	@tests/run-binaries --shipped-may-fail $(patsubst $(BUILD)/%,$(SPEC_EDIT_DIR)/build/%,$(UNIT_BIN))
	$(PYTHON) -m pytest -q tests/spec_edit

spec-diff: ## what the spec changed since REF (default HEAD), in words: make spec-diff REF=main
	$(PYTHON) -m generator.spec_diff $(REF)
