"""Where the firmware tests find what `make firmware` and `make` built."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("BUILD", os.path.join(ROOT, "build"))
REPLAY = os.path.join(BUILD, "replay")
FW_REPLAY = os.path.join(BUILD, "firmware", "replay")
PREP = os.path.join(BUILD, "firmware", "replay-prep")
ELF = os.path.join(BUILD, "firmware", "landd-fw-test.elf")  # the test hooks (firmware/README.md)
FLIGHT_ELF = os.path.join(BUILD, "firmware", "landd-fw.elf")
LOGS = os.environ.get("LOGS", os.path.join(ROOT, "..", "shared", "logs"))
