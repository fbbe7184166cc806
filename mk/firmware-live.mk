# --- firmware live --- the firmware in QEMU over python-can's slcan interface, in real time
# (issue 17 §3 "Live"; no CAN in the kernel: runs natively): that the guest keeps real time
# (tests/firmware/test_live.py) and six vcan scenarios flown at it with the vcan tests'
# expectations (tests/firmware/test_live_flights.py), inputs capped at 25 Hz because the
# emulated UART carries no more (firmware/README.md), and the DroneCAN node (below). ~4 min.
.PHONY: test-firmware-live firmware-live-bins test-firmware-live-run
# tests/firmware/test_live_dronecan.py: the image as DroneCAN node 42 against the dronecan
# package (a short flight of stock messages, NodeStatus, GetNodeInfo, GetSet, ExecuteOpcode,
# RestartNode): ~1 min more. Every test marked realtime runs here (test_qemu_node.py's
# watchdog catch-up too): QEMU without -icount, so they need a core to themselves; make
# test runs them after the VM (test-firmware-live-run, built by firmware-live-bins first).
test-firmware-live: deps ## the firmware in QEMU over SLCAN in real time: its clock, six live flights, DroneCAN
	$(MAKE) --no-print-directory firmware-live-bins
	$(MAKE) --no-print-directory test-firmware-live-run

firmware-live-bins:
	@scripts/install-deps firmware
	$(MAKE) --no-print-directory $(FW_TEST_ELF) $(FW_TEST_DC_ELF)

test-firmware-live-run:
	PYTHONPATH=$(CURDIR) BUILD=$(abspath $(BUILD)) $(PYTHON) -m pytest -q -rA -m realtime tests/firmware

# The link's capacity (firmware/README.md "The live tests"): the normal flight at each input
# period floor given, its lag and throughput printed; nothing asserted. ~2 min.
PERIODS ?= 0.01 0.02 0.03 0.04
.PHONY: firmware-link-capacity
firmware-link-capacity: deps ## measure how many frames/s the firmware's SLCAN link in QEMU carries
	$(MAKE) --no-print-directory $(FW_TEST_ELF)
	PYTHONPATH=.:tests/firmware:tests/common $(PYTHON) tests/firmware/link_capacity.py $(PERIODS)
# --- end of firmware live ---
