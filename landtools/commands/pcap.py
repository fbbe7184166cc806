"""landtools pcap: the command of landtools/pcap.py (python3 -m landtools.pcap still works)."""
from ..pcap import main  # noqa: F401
