# PX4 flight logs replayed through landd (tools/replay.c, landtools replay; docs/replay.md).
# `make replay LOGS=dir` converts every .ulg in dir, runs the offline harness on every core
# (the fleet path, landtools/fleet), compares with PX4's own detector and prints one table;
# PNG timelines, results.json and an optional HTML report land in REPLAY_OUT. BUS=1 takes
# the sequential path instead, which also plays each log to the node on vcan0 through
# scripts/with-vcan, in real time.
REPLAY_BIN := $(BUILD)/replay
# More generations, fixed wing, VTOL (its README's table gives each log's targets).
LOGS_GEN ?= ../shared/logs-generations
# The fleet path (docs/replay.md "Fleet replay"): JOBS=N logs at once (default, 0 or empty:
# all cores), AGAINST=REF (a git revision of spec/ or a params file), HTML=FILE,
# DASK=tcp://host:8786, TIMEOUT=s per log. Offline only: the bus path plays in real time on
# one vcan0, so it stays sequential (BUS=1).
BUS ?= 0
# TRANSPORT=dronecan: each log becomes the stock DroneCAN bus (landtools ulog2can --transport
# dronecan; docs/replay.md "DroneCAN") instead of landd's classic frames. Offline only.
TRANSPORT ?= classic
REPLAY_OUT ?= $(BUILD)/replay-results
FLEET_ARGS = --jobs $(or $(JOBS),0) $(if $(AGAINST),--against $(AGAINST)) \
	$(if $(HTML),--html $(HTML)) $(if $(DASK),--dask $(DASK)) $(if $(TIMEOUT),--timeout $(TIMEOUT))
.PHONY: replay test-replay test-replay-generations test-replay-dronecan test-fleet

$(REPLAY_BIN): tools/replay.c tools/candump_line.c tools/candump_line.h tools/candump_file.c tools/candump_file.h tools/out_file.c tools/out_file.h $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(HEADERS) $(NODE_HEADERS)
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -Iruntime/host -Itools $< tools/candump_line.c tools/candump_file.c tools/out_file.c $(NODE_TEST_OBJ) $(BUILD)/liblandd.a $(LDLIBS_ALL) -o $@

# The folders the target names are made here: on a fresh clone neither REPLAY_OUT nor HTML's
# folder is there yet, and the tool refuses --json/--html into a missing folder up front.
replay: $(REPLAY_BIN) $(if $(filter 1,$(BUS)),$(BUILD)/landd) ## PX4 logs in LOGS=dir through landd, every core (JOBS=N; BUS=1: sequential, also on vcan)
	@mkdir -p "$(REPLAY_OUT)" $(if $(HTML),"$(dir $(HTML))")
	$(PYTHON) -m landtools replay --replay $(REPLAY_BIN) --out $(REPLAY_OUT) --json $(REPLAY_OUT)/results.json \
	    --transport $(TRANSPORT) \
	    $(if $(filter 1,$(BUS)),--bus,$(FLEET_ARGS)) $(LOGS)

# The fleet path on small synthetic logs (~2 min): parallel workers, a row per failed log,
# timeouts, resume, --against (a params file, a git revision), --html in headless Chromium,
# --dask on a LocalCluster. Chromium and dask[distributed] are prerequisites (make deps).
test-fleet: $(REPLAY_BIN) ## fleet replay: parallel, resume, --against, --html (Chromium), --dask (LocalCluster)
	$(PYTHON) -m pytest -q tests/tools/test_fleet_*.py

# Offline (~10 s): the targets of docs/replay.md on the real logs in LOGS. The project's
# own tests never need them (tests/tools writes its own small ULogs), but these checks do:
# without the folder they fail, saying so, unless NO_PX4_LOGS=1 leaves them out on purpose
# (then each says loudly that it checked nothing).
# $(call need_logs,PATH,TARGET): true when PATH is there, else fails or says it is left out.
need_logs = if [ -e "$(1)" ]; then true; elif [ "$(NO_PX4_LOGS)" = 1 ]; then \
    echo "$(2): NOT CHECKED: no $(1), and NO_PX4_LOGS=1 leaves PX4 log agreement out"; false; \
    else echo "$(2): no $(1): PX4 logs are needed for this check (LOGS=dir, LOGS_GEN=dir; NO_PX4_LOGS=1 leaves it out)" >&2; exit 1; fi
test-replay: $(REPLAY_BIN) ## offline replay of LOGS against PX4's recorded decisions, with targets
	@if $(call need_logs,$(LOGS),test-replay); then $(PYTHON) -m landtools replay --check --out $(REPLAY_OUT) $(LOGS); fi

# The same for LOGS_GEN, offline, against the targets its README's table gives per log (landed
# agreement at least the model's less 0.2 points, every PX4 landed transition; fixed wing and
# VTOL, without a model figure: every landed transition, agreement reported). Logs whose miss
# is explained but not fixed are held to the floor REPLAY_FLOORS documents (its measured
# figure; their timeline PNGs are written). Then tests/tools/derived_logs.py: logs of that folder
# with a topic left out (a logger profile that did not log it), each held to its original's
# agreement. About 30 s; a timeout per run keeps it bounded.
REPLAY_FLOORS ?= tools/replay-floors.yaml
test-replay-generations: $(REPLAY_BIN) ## ../shared/logs-generations offline against its README's per-log targets
	@if $(call need_logs,$(LOGS_GEN)/README.md,test-replay-generations); then timeout 300 $(PYTHON) -m landtools \
	    replay --check --targets $(LOGS_GEN)/README.md --floors $(REPLAY_FLOORS) --out $(REPLAY_OUT)/generations $(LOGS_GEN) && \
	    timeout 300 $(PYTHON) tests/tools/derived_logs.py $(LOGS_GEN) $(REPLAY_OUT)/derived; fi

# Issue 22's proof on real logs: every log of LOGS and LOGS_GEN as the stock DroneCAN bus
# (ulog2can --transport dronecan, packed by the dronecan package), through the node's own
# DroneCAN intake offline; a multicopter log needs landed >= 99 %, every PX4 landed transition
# matched within 0.5 s and none extra, or is held to the floor REPLAY_FLOORS_DC documents (its
# measured figure, why, the timeline PNG the run writes). Fixed wing and VTOL are reported.
# About 50 s.
REPLAY_FLOORS_DC ?= tools/replay-floors-dronecan.yaml
test-replay-dronecan: $(REPLAY_BIN) ## LOGS and LOGS_GEN on the stock DroneCAN bus, offline, against issue 22's target or each log's floor
	@if $(call need_logs,$(LOGS),test-replay-dronecan) && $(call need_logs,$(LOGS_GEN),test-replay-dronecan); then \
	    timeout 600 $(PYTHON) -m landtools replay --check --transport dronecan --floors $(REPLAY_FLOORS_DC) \
	    --replay $(REPLAY_BIN) --out $(REPLAY_OUT)/dronecan $(LOGS) $(LOGS_GEN); fi
