"""`landtools COMMAND [ARGS]`: one entry point, a subcommand per tool, as cantools does.
Each command's own arguments are its module's (landtools/commands/), so
`landtools COMMAND --help` tells them."""
import importlib
import sys
from typing import Optional, Sequence

# name -> (module under landtools.commands, what it does)
COMMANDS = {
    "monitor": ("monitor", "landmon: live view of a landd node on a CAN bus, or of captures"),
    "plot": ("plot", "landplot: a capture to a PNG timeline of states and inputs"),
    "param": ("param", "landparam: get, set and list a running node's parameters over CAN"),
    "flight": ("flight", "the built-in scripted flights: list, log (candump -l), play"),
    "ulog2can": ("ulog2can", "a PX4 ULog to landd's input frames (candump -l log, or played)"),
    "replay": ("replay", "every PX4 log of a folder through landd, compared with PX4's detector"),
    "compare": ("compare", "landd's states in a log against PX4's vehicle_land_detected"),
}


def usage() -> str:
    lines = ["usage: landtools COMMAND [ARGS...]   (landtools COMMAND --help for its arguments)", "",
             "commands:"]
    lines += [f"  {n:9} {what}" for n, (_, what) in COMMANDS.items()]
    return "\n".join(lines) + "\n"


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        sys.stdout.write(usage())
        return 0 if args else 2
    name, rest = args[0], args[1:]
    if name not in COMMANDS:
        sys.stderr.write(f"landtools: unknown command {name!r}\n" + usage())
        return 2
    module = importlib.import_module(f"landtools.commands.{COMMANDS[name][0]}")
    try:
        return module.main(rest)
    except OSError as e:
        # A file, folder or bus named on the command line that cannot be used: one line
        # saying which and why, as a command-line tool does, not a traceback.
        sys.stderr.write(f"landtools {name}: {os_error_text(e)}\n")
        return 1
    except ValueError as e:
        from .px4log.ulog import MissingField, UnreadableLog  # numpy: only when needed
        if not isinstance(e, (MissingField, UnreadableLog)):
            raise
        sys.stderr.write(f"landtools {name}: {e}\n")
        return 1


def os_error_text(e: OSError) -> str:
    """An OSError as a tool says it: the path (or paths) and why."""
    where = [str(x) for x in (e.filename, e.filename2) if x is not None]
    why = e.strerror or str(e)
    return f"{' -> '.join(where)}: {why}" if where else why


def monitor() -> int:
    """The landmon console script."""
    return main(["monitor", *sys.argv[1:]])


def plot() -> int:
    """The landplot console script."""
    return main(["plot", *sys.argv[1:]])


def param() -> int:
    """The landparam console script."""
    return main(["param", *sys.argv[1:]])
