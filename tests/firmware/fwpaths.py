"""Where the firmware tests find what `make firmware` and `make` built."""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
BUILD = os.environ.get("BUILD", os.path.join(ROOT, "build"))
REPLAY = os.path.join(BUILD, "replay")
FW_REPLAY = os.path.join(BUILD, "firmware", "replay")
ELF = os.path.join(BUILD, "firmware", "landd-fw.elf")
LOGS = os.environ.get("LOGS", os.path.join(ROOT, "..", "shared", "logs"))
