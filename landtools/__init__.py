"""landtools: the Python side of landd, one package.

Commands (`landtools COMMAND`, or `python3 -m landtools COMMAND`; landtools/cli.py):
monitor (landmon), plot (landplot), param (landparam), flight (scripted flights),
ulog2can, replay and compare (PX4 flight logs, landtools/px4log/).

Every tool reads the spec and the DBC of the landd checkout it runs from through one
loader (landtools/spec.py, found by landtools/checkout.py), encodes and decodes with one
codec (codec.py), carries one frame type (frame.py) and reads captures with one reader
(candump.py)."""

__version__ = "0.1.0"
