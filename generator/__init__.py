"""landd generator: spec/*.yaml -> validated model -> C tables in gen/ (jinja2)."""

# Bumped whenever the generated code changes shape; printed in every banner.
VERSION = "0.1.0"
# Must equal LANDD_CORE_ABI in runtime/core/landd.h; the generated header #errors otherwise.
CORE_ABI = 2
