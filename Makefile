# landd: spec/ -> generator/ -> gen/ (committed) + runtime/ -> node, tests, cross build.
# The rules live in mk/*.mk, one file per component; this file holds the shared variables
# and the targets a user starts from. `make help` lists every target.

PYTHON ?= python3
CC ?= gcc
BUILD ?= build
# The generated sources built against (make test-e2e builds a variant's).
GEN ?= gen
OPT ?= -O2 -g
STRICT := -std=c11 -Wall -Wextra -Werror -pedantic
CFLAGS_ALL = $(STRICT) $(OPT) $(EXTRA_CFLAGS) $(VEHICLE_DEFS) -Iruntime/core -Iruntime/node -Iruntime/dronecan -I$(GEN)
LDLIBS_ALL = $(EXTRA_LDFLAGS) -lm
# PX4 logs for the replay checks (without the folder they fail; NO_PX4_LOGS=1 leaves them out, loudly).
LOGS ?= ../shared/logs

# Which vehicles' tables the build holds (all by default); the others are left out.
ALL_VEHICLES := $(patsubst $(GEN)/landd_vehicle_%.c,%,$(sort $(wildcard $(GEN)/landd_vehicle_*.c)))
VEHICLES ?= $(ALL_VEHICLES)
OMITTED := $(filter-out $(VEHICLES),$(ALL_VEHICLES))
VEHICLE_DEFS := $(foreach v,$(OMITTED),-DLANDD_OMIT_VEHICLE_$(shell echo $(v) | tr a-z A-Z))

.PHONY: all check test demo help deps clean
all: gen ## regenerate gen/ from the spec and build the library, the node and the replay harness
	$(MAKE) lib node $(BUILD)/replay

include mk/generator.mk
include mk/core.mk
include mk/node.mk
include mk/fixtures.mk
include mk/linux.mk
include mk/tools.mk
include mk/replay.mk
include mk/e2e.mk
include mk/hardening.mk
include mk/vcan.mk
include mk/bench.mk
include mk/portable.mk
include mk/firmware.mk
include mk/firmware-live.mk
include mk/bench-m4.mk
include mk/bench-secure.mk
include mk/spec-edit.mk
include mk/dronecan.mk
include mk/secoc.mk

# The edit loop's tier: host only, no VM (102 s between two edits on an idle 2-core machine,
# 187 s the first time in a fresh clone): everything is built
# first, then the five suites run two at a time (each prints its own block of output).
CHECK_SUITES := test-unit test-generator test-tools test-replay lint
.PHONY: check-suites
check: ## fast tier: gen/ fresh, generator, unit and tool tests, offline replay, lint (host only)
	$(MAKE) check-gen
	$(MAKE) unit $(BUILD)/replay $(BUILD)/landd $(CODEC_TOOL)
	$(MAKE) -k -j2 --output-sync=target check-suites PYTEST_TIER='-m "not slow"'

check-suites: $(CHECK_SUITES)

# Every test; the first failure stops it. The vcan part runs natively or in one VM
# (scripts/with-vcan), never skipped. What runs in real time has its binaries built first
# (test-beside-bins), then runs in the background, one after another: the VM, then the
# firmware's real-time tests (test-firmware-live-run: QEMU fed against the host's clock
# must not share the CPU with the VM). The host-only steps run meanwhile at nice 10
# (scripts/test-steps), the firmware's -icount tests among them. Each step's time is
# printed after it (and all of them at the end), so a CI log shows where its minutes went.
TEST_STEPS := check-gen test-generator test-unit test-dronecan test-secoc test-cxx cross test-bench test-cmake test-e2e \
    test-spec-edit test-tools test-installed test-replay test-replay-generations test-replay-dronecan test-fleet test-hardening-host \
    verify test-firmware
.PHONY: test-beside-bins
test-beside-bins: test-bus-bins firmware-live-bins
test: deps ## every test (what CI runs): make check, portable build, firmware (offline and live), E2E, spec edit, replay and fleet, sanitizers, fuzzing, vcan, spin
	@BUILD=$(BUILD) MAKE=$(MAKE) scripts/test-steps --beside test-beside-bins:test-bus-run,test-firmware-live-run $(TEST_STEPS)

demo: ## the node on vcan0, fed the built-in scripted flight (natively or in a VM)
	@scripts/install-deps demo
	$(MAKE) node
	scripts/with-vcan $(PYTHON) -m landtools.demo

deps: ## install what building and testing needs (Debian and pip packages, only the missing)
	@scripts/install-deps

clean: ## remove build/
	rm -rf $(BUILD)

help: ## this list
	@grep -hE '^[a-zA-Z0-9_.-]+:.*## ' Makefile mk/*.mk | \
	    awk -F':.*## ' '{ printf "  %-20s %s\n", $$1, $$2 }'
