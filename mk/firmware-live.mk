# --- firmware live --- the firmware in QEMU over python-can's slcan interface, in real time
# (issue 17 §3 "Live"; no CAN in the kernel: runs natively). test-firmware-live: the harness
# and that the guest keeps real time (tests/firmware/test_live.py, ~15 s).
# test-firmware-live-flights: the vcan scenarios flown at it (tests/firmware/live_flights.py,
# ~2.5 min), which fail on this machine: the emulated UART carries the flight's frames late
# (see that file).
.PHONY: test-firmware-live test-firmware-live-flights
test-firmware-live: deps
	$(MAKE) --no-print-directory $(FW_ELF)
	$(PYTHON) -m pytest -q tests/firmware/test_live.py

test-firmware-live-flights: deps
	$(MAKE) --no-print-directory $(FW_ELF)
	$(PYTHON) -m pytest -q tests/firmware/live_flights.py
# --- end of firmware live ---
