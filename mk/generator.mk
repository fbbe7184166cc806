# The generator: spec/ -> gen/ (generator/, tests/generator/).
.PHONY: gen check-gen test-generator

gen: ## regenerate gen/ from spec/ (writes nothing unless the whole spec is clean)
	$(PYTHON) -m generator

check-gen: ## fail when gen/ is not byte for byte what the spec renders
	$(PYTHON) -m generator --check

# Packs/unpacks frames with the generated codecs for tests/generator/test_frames.py (cantools interop).
CODEC_TOOL := $(BUILD)/tests/codec_tool
$(CODEC_TOOL): tests/tools/codec_tool.c $(BUILD)/liblandd.a $(HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) $< $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

test-generator: $(CODEC_TOOL) ## generator tests (pytest): output, spec-error corpus, frames, docs
	$(PYTHON) -m pytest -q $(PYTEST_TIER) tests/generator
