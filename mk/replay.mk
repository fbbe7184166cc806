# PX4 flight logs replayed through landd (tools/replay.c, landtools replay; docs/replay.md).
# `make replay LOGS=dir` converts every .ulg in dir, runs the offline harness and (BUS=1, the
# default) the node on vcan0 through scripts/with-vcan, compares with PX4's own detector and
# prints one table; PNG timelines and JSON land in REPLAY_OUT.
REPLAY_BIN := $(BUILD)/replay
# More generations, fixed wing, VTOL (its README's table gives each log's targets).
LOGS_GEN ?= ../shared/logs-generations
# The fleet path (landtools/fleet, docs/replay.md "Fleet replay"): JOBS=N logs at once (0 or
# empty: all cores), AGAINST=REF (a git revision of spec/ or a params file), HTML=FILE,
# DASK=tcp://host:8786, TIMEOUT=s per log. Any of them selects it; it is offline only (the
# bus path plays in real time on one vcan0), so BUS defaults to 0 then.
FLEET_VARS := $(strip $(foreach v,JOBS AGAINST HTML DASK TIMEOUT,$(if $(filter undefined,$(origin $(v))),,$(v))))
ifneq ($(FLEET_VARS),)
BUS ?= 0
endif
BUS ?= 1
REPLAY_OUT ?= $(BUILD)/replay-results
FLEET_ARGS = $(if $(FLEET_VARS),--jobs $(or $(JOBS),0)) $(if $(AGAINST),--against $(AGAINST)) \
	$(if $(HTML),--html $(HTML)) $(if $(DASK),--dask $(DASK)) $(if $(TIMEOUT),--timeout $(TIMEOUT))
.PHONY: replay test-replay test-replay-generations test-fleet

$(REPLAY_BIN): tools/replay.c tools/candump_line.c tools/candump_line.h tools/candump_file.c tools/candump_file.h $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(HEADERS) $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/linux -Itools $< tools/candump_line.c tools/candump_file.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

replay: $(REPLAY_BIN) $(if $(filter 1,$(BUS)),$(BUILD)/landd) ## PX4 logs in LOGS=dir through landd (BUS=0: offline only; JOBS=N: the fleet path)
	$(PYTHON) -m landtools replay --out $(REPLAY_OUT) --json $(REPLAY_OUT)/results.json $(if $(filter 1,$(BUS)),--bus) \
	    $(FLEET_ARGS) $(LOGS)

# The fleet path on small synthetic logs (~2 min): parallel workers, a row per failed log,
# timeouts, resume, --against (a params file, a git revision), --html in headless Chromium,
# --dask on a LocalCluster. Chromium and dask[distributed] are prerequisites (make deps).
test-fleet: $(REPLAY_BIN) ## fleet replay: parallel, resume, --against, --html (Chromium), --dask (LocalCluster)
	$(PYTHON) -m pytest -q tests/tools/test_fleet_local.py tests/tools/test_fleet_regress.py \
	    tests/tools/test_fleet_html.py tests/tools/test_fleet_dask.py

# An extra check, offline only (~10 s): the targets of docs/replay.md on the real logs when
# LOGS exists. The project's own tests never need them (tests/tools writes its own small
# ULogs), so without the folder this says so and checks nothing.
test-replay: $(REPLAY_BIN) ## offline replay of LOGS against PX4's recorded decisions, with targets
	@if [ -d "$(LOGS)" ]; then $(PYTHON) -m landtools replay --check --out $(REPLAY_OUT) $(LOGS); \
	else echo "test-replay: no $(LOGS): PX4 log agreement not checked (an optional extra)"; fi

# The same for LOGS_GEN, offline, against the targets its README's table gives per log (landed
# agreement at least the model's less 0.2 points, every PX4 landed transition; fixed wing and
# VTOL, without a model figure: every landed transition, agreement reported). Logs whose miss
# is explained but not fixed are held to the floor REPLAY_FLOORS documents (its measured
# figure; their timeline PNGs are written). About 15 s; a timeout per run keeps it bounded.
REPLAY_FLOORS ?= tools/replay-floors.yaml
test-replay-generations: $(REPLAY_BIN) ## ../shared/logs-generations offline against its README's per-log targets
	@if [ -f "$(LOGS_GEN)/README.md" ]; then timeout 300 $(PYTHON) -m landtools replay --check \
	    --targets $(LOGS_GEN)/README.md --floors $(REPLAY_FLOORS) --out $(REPLAY_OUT)/generations $(LOGS_GEN); \
	else echo "test-replay-generations: no $(LOGS_GEN)/README.md: not checked (an optional extra)"; fi
