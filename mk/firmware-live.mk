# --- firmware live --- the firmware in QEMU over python-can's slcan interface, in real time
# (issue 17 §3 "Live"; no CAN in the kernel: runs natively): that the guest keeps real time
# (tests/firmware/test_live.py) and six vcan scenarios flown at it with the vcan tests'
# expectations (tests/firmware/test_live_flights.py), inputs capped at 25 Hz because the
# emulated UART carries no more (firmware/README.md). ~3 min.
.PHONY: test-firmware-live
test-firmware-live: deps ## the firmware in QEMU over SLCAN in real time: its clock and six live flights
	$(MAKE) --no-print-directory $(FW_TEST_ELF)
	PYTHONPATH=$(CURDIR) $(PYTHON) -m pytest -q -rA tests/firmware/test_live.py tests/firmware/test_live_flights.py

# The link's capacity (firmware/README.md "The live tests"): the normal flight at each input
# period floor given, its lag and throughput printed; nothing asserted. ~2 min.
PERIODS ?= 0.01 0.02 0.03 0.04
.PHONY: firmware-link-capacity
firmware-link-capacity: deps ## measure how many frames/s the firmware's SLCAN link in QEMU carries
	$(MAKE) --no-print-directory $(FW_TEST_ELF)
	PYTHONPATH=.:tests/firmware:tests/common $(PYTHON) tests/firmware/link_capacity.py $(PERIODS)
# --- end of firmware live ---
