# Engineer tools (tools/, tests/tools/): landmon, landplot, landparam, the scripted flights,
# the docs they make, and the state diagrams. gen/params.md and gen/landd_<vehicle>.dot come
# from `make gen` (generator/docs.py) and are checked fresh with the rest of gen/. The SVGs
# are not committed: their bytes depend on the graphviz version and the fonts installed.
DOT_SRC := $(sort $(wildcard gen/landd_*.dot))
DIAGRAMS := $(patsubst gen/%.dot,$(BUILD)/diagrams/%.svg,$(DOT_SRC))
DOCS_T := 17.3
.PHONY: diagrams docs-tools test-tools test-installed

diagrams: $(DIAGRAMS) ## render gen/landd_<vehicle>.dot to build/diagrams/*.svg

$(BUILD)/diagrams/%.svg: gen/%.dot
	@mkdir -p $(dir $@)
	dot -Tsvg $< -o $@

# docs/landmon.txt and docs/landplot.png: the monitor's view and the plot of the scripted
# normal flight run through the node's logic (build/replay); tests/tools/test_tool_docs.py
# checks the text is what the tools render now.
docs-tools: $(BUILD)/replay ## remake docs/landmon.txt and docs/landplot.png
	@mkdir -p $(BUILD)/docs
	$(PYTHON) -m landtools flight log --scenario normal > $(BUILD)/docs/normal.log
	$(BUILD)/replay -o $(BUILD)/docs/landd.log $(BUILD)/docs/normal.log
	$(PYTHON) -m landtools monitor --log $(BUILD)/docs/normal.log $(BUILD)/docs/landd.log --at $(DOCS_T) > docs/landmon.txt
	$(PYTHON) -m landtools plot $(BUILD)/docs/normal.log -o docs/landplot.png --title "landtools flight normal, through landd"

# tests/tools/test_landmon.py decodes frames the generated C packs (codec_tool). The fleet
# replay's tests (a browser, a Dask cluster) are make test-fleet's, outside make check.
test-tools: $(BUILD)/replay $(CODEC_TOOL) $(BUILD)/landd ## tool tests (pytest): ulog2can, replay, landmon, landplot, candump
	$(PYTHON) -m pytest -q $(PYTEST_TIER) tests/tools --ignore-glob='tests/tools/test_fleet_*' --ignore=tests/tools/test_installed.py

# landtools as a user installs it: a wheel into a fresh venv (dependencies from the
# registry), README's "The Python tools" commands run outside the clone (~1 min, mostly pip).
test-installed: ## the wheel in a fresh venv: README's Python-tools commands outside a clone
	$(PYTHON) -m pytest -q tests/tools/test_installed.py
