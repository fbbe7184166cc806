# Editing the spec as its users do (docs/adding-a-sensor.md): the worked example's edits
# (tests/spec_edit/wow_edit.py) applied to two copies of spec/, the switch as an optional
# group in $(SPEC_EDIT_DIR) and as a required one in $(SPEC_EDIT_REQ_DIR), each with its own
# gen/ and build. On each: every host cmocka binary built against the spec (the machinery
# must pass; the checks of the shipped detector's behaviour may fail, and are counted
# apart; the binaries on the machinery's fixture spec, mk/fixtures.mk, cannot see the edit
# and are not run again), then the machinery's pytest files that read spec/, gen/ or build/
# (SPEC_EDIT_PYTEST), pointed at the copy by LANDD_SPEC/LANDD_GEN/LANDD_BUILD
# (tests/common/paths.py), and the E2E variant (mk/e2e.mk) made from the copy. Last the example is flown offline (tests/spec_edit/test_wow.py).
# A third copy, $(SPEC_EDIT_BARO_DIR), holds an edit unlike the example in every part
# (tests/spec_edit/barometer_edit.py: a required float sensor, a parameter, a vehicle of
# the user's own): the same machinery runs on it, so that no test passes only on the
# shipped spec's exact text.
# spec-diff: what an edit changes, for a reviewer (python3 -m generator.spec_diff).
SPEC_EDIT_DIR := $(BUILD)/spec-edit
SPEC_EDIT_REQ_DIR := $(BUILD)/spec-edit-required
SPEC_EDIT_BARO_DIR := $(BUILD)/spec-edit-barometer
# The machinery's pytest files whose result depends on the spec they read. Left out, as the
# same on any spec: the rest of tests/tools (ULog conversion, the package's layout, the
# docs' pictures of the shipped flight), tests/generator's files that make specs of their
# own, and those whose subject is the committed gen/ itself (test_output: gen/ is fresh).
# SPEC_EDIT_PYTEST reads what `optional` changes (the DBC and its comments, the dissector,
# the decoded bitmasks): on both copies. SPEC_EDIT_PYTEST_ONCE (the spec-error corpus, the
# docs and diagrams) reads the text, the same in both but for one line: on the required
# copy only, without the corpus' own shifted-lines variant (the edit is such a shift).
SPEC_EDIT_PYTEST := tests/generator/test_frames.py tests/generator/test_dissector.py \
    tests/tools/test_landmon.py tests/tools/test_spec.py tests/tools/test_replay_inputs.py \
    tests/e2e/test_e2e_variant.py
SPEC_EDIT_PYTEST_ONCE := tests/generator/test_spec_errors.py tests/generator/test_docs.py \
    -k "not survives_an_unrelated_edit"
# -j2 unless make already runs under a jobserver (make -jN test): the two cores.
SPEC_EDIT_J = $(if $(findstring jobserver,$(MAKEFLAGS)),,-j2)
REF ?= HEAD
.PHONY: spec-edit-gen test-spec-edit spec-diff

spec-edit-gen: ## the worked example (weight on wheels, optional and required) and a barometer edit applied to copies of spec/, and their gen/
	$(PYTHON) tests/spec_edit/wow_edit.py spec $(SPEC_EDIT_DIR)/spec
	$(PYTHON) -m generator --spec $(SPEC_EDIT_DIR)/spec --out $(SPEC_EDIT_DIR)/gen
	$(PYTHON) tests/spec_edit/wow_edit.py --required spec $(SPEC_EDIT_REQ_DIR)/spec
	$(PYTHON) -m generator --spec $(SPEC_EDIT_REQ_DIR)/spec --out $(SPEC_EDIT_REQ_DIR)/gen
	$(PYTHON) tests/spec_edit/barometer_edit.py spec $(SPEC_EDIT_BARO_DIR)/spec
	$(PYTHON) -m generator --spec $(SPEC_EDIT_BARO_DIR)/spec --out $(SPEC_EDIT_BARO_DIR)/gen

# $(call spec_edit_run,DIR,PYTEST FILES): the machinery on the copy in DIR.
define spec_edit_run
	@echo "== test-spec-edit: $(1)/spec"
	$(MAKE) $(SPEC_EDIT_J) --no-print-directory GEN=$(1)/gen BUILD=$(1)/build $(patsubst $(BUILD)/%,$(1)/build/%,$(SPEC_UNIT_BIN) $(REPLAY_BIN) $(CODEC_TOOL) $(BUILD)/landd)
	$(MAKE) $(SPEC_EDIT_J) --no-print-directory BUILD=$(1)/build E2E_FROM=$(1)/spec e2e-node
	@tests/run-binaries --shipped-may-fail $(patsubst $(BUILD)/%,$(1)/build/%,$(SPEC_UNIT_BIN)) \
	    $(1)/build/e2e/build/tests/test_node_e2e
	LANDD_SPEC=$(abspath $(1)/spec) LANDD_GEN=$(abspath $(1)/gen) LANDD_BUILD=$(abspath $(1)/build) \
	    $(PYTHON) -m pytest -q $(2)
endef

test-spec-edit: spec-edit-gen ## the worked example (optional, required) and a barometer edit: machinery tests on each edited copy, then flown offline
	$(call spec_edit_run,$(SPEC_EDIT_DIR),$(SPEC_EDIT_PYTEST))
	$(call spec_edit_run,$(SPEC_EDIT_REQ_DIR),$(SPEC_EDIT_PYTEST) $(SPEC_EDIT_PYTEST_ONCE))
	$(call spec_edit_run,$(SPEC_EDIT_BARO_DIR),$(SPEC_EDIT_PYTEST) $(SPEC_EDIT_PYTEST_ONCE))
	$(PYTHON) -m pytest -q tests/spec_edit

spec-diff: ## what the spec changed since REF (default HEAD), in words: make spec-diff REF=main
	$(PYTHON) -m generator.spec_diff $(if $(REF),-- '$(REF)')
