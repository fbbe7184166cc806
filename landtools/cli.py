# PYTHON_ARGCOMPLETE_OK (argcomplete: this entry point completes its arguments)
"""`landtools COMMAND [ARGS]`: one entry point, a subcommand per tool, as cantools does.
Each command's own arguments are its module's (landtools/commands/), so
`landtools COMMAND --help` (or `landtools help COMMAND`) tells them."""
import argparse
import importlib
import os
import sys
from typing import Optional, Sequence

# name -> (module under landtools.commands, what it does)
COMMANDS = {
    "monitor": ("monitor", "landmon: live view of a landd node on a CAN bus, or of captures"),
    "plot": ("plot", "landplot: a capture to a PNG timeline of states and inputs"),
    "param": ("param", "landparam: get, set and list a running node's parameters over CAN"),
    "key": ("key", "the keys of secured parameter sets: generate, provision into a node's key store"),
    "flight": ("flight", "the built-in scripted flights: list, log (candump -l), play"),
    "ulog2can": ("ulog2can", "a PX4 ULog to landd's input frames (candump -l log, or played)"),
    "replay": ("replay", "every PX4 log of a folder through landd, compared with PX4's detector"),
    "compare": ("compare", "landd's states in a log against PX4's vehicle_land_detected"),
    "pcap": ("pcap", "candump -l logs to one pcap file for Wireshark/tshark (gen/landd.lua)"),
}


def usage() -> str:
    from . import checkout
    lines = ["usage: landtools COMMAND [ARGS...]   (landtools help COMMAND, or COMMAND --help, for its arguments)",
             "       landtools --version", "", "commands:"]
    lines += [f"  {n:9} {what}" for n, (_, what) in COMMANDS.items()]
    lines += ["", checkout.HELP,
              "Shell completion (pip install landtools[completion]): "
              'eval "$(register-python-argcomplete landtools)"']
    return "\n".join(lines) + "\n"


def _complete(alias: Optional[str] = None) -> Optional[str]:
    """Under argcomplete (_ARGCOMPLETE set by its shell hook): completes the command name,
    or, once one is typed, that command's own options through its own parser. The words
    come from the shell's COMP_LINE (argv is empty then). Returns the command whose parser
    completes (main runs it, and argcomplete prints the candidates and exits at its
    parse_args), or None; without argcomplete installed, nothing happens. alias: the
    command a console script is (landmon: monitor), whose line is all its own."""
    if "_ARGCOMPLETE" not in os.environ:
        return None
    try:
        import argcomplete
    except ImportError:
        return None
    line, point = os.environ.get("COMP_LINE", ""), int(os.environ.get("COMP_POINT", "0"))
    words = line[:point].split()
    if alias is not None:
        _complete_with_own_parser(argcomplete)
        return alias
    typing_command = len(words) < 2 or (len(words) == 2 and not line[:point].endswith(" "))
    if typing_command or words[1] not in COMMANDS:
        top = argparse.ArgumentParser(prog="landtools")
        top.add_argument("command", choices=[*COMMANDS, "help"])
        argcomplete.autocomplete(top)
        return None
    name = words[1]
    # The command's own parser sees its line without the command word.
    cut = line.index(name, len(words[0])) + len(name)
    os.environ["COMP_LINE"], os.environ["COMP_POINT"] = line[:len(words[0])] + line[cut:], str(point - cut + len(words[0]))
    _complete_with_own_parser(argcomplete)
    return name


def _complete_with_own_parser(argcomplete) -> None:
    """The next parse_args (the command's own parser) completes instead of parsing."""
    original = argparse.ArgumentParser.parse_args

    def parse_args(self, *a, **kw):
        argcomplete.autocomplete(self)
        return original(self, *a, **kw)
    argparse.ArgumentParser.parse_args = parse_args


def _version() -> str:
    from . import __version__, checkout
    try:
        where = checkout.find_root() or checkout.shipped()
    except checkout.NoCheckout as e:
        where = e
    return f"landtools {__version__} (spec and DBC: {where or 'none found'})\n"


def main(argv: Optional[Sequence[str]] = None, name: Optional[str] = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if name is not None:
        args.insert(0, name)
    completing = _complete(name)
    if completing:
        args = [completing]
    if not args or args[0] in ("-h", "--help"):
        sys.stdout.write(usage())
        return 0 if args else 2
    if args[0] in ("-V", "--version"):
        sys.stdout.write(_version())
        return 0
    if args[0] == "help":
        if len(args) == 1:
            sys.stdout.write(usage())
            return 0
        args = [args[1], "--help"]
    name, rest = args[0], args[1:]
    if name not in COMMANDS:
        sys.stderr.write(f"landtools: unknown command {name!r}\n" + usage())
        return 2
    from . import checkout
    module = importlib.import_module(f"landtools.commands.{COMMANDS[name][0]}")
    try:
        return module.main(rest)
    except checkout.NoCheckout as e:
        # What the command needs from landd and how to supply it, in one line.
        sys.stderr.write(f"landtools {name}: {e}\n")
        return 2
    except MissingExtra as e:
        sys.stderr.write(f"landtools {name}: {e}\n")
        return 2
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


class MissingExtra(ImportError):
    """An optional feature whose packages are not installed."""


def need(module: str, extra: str, option: str) -> None:
    """Raises MissingExtra naming the extra that brings module, for option."""
    import importlib.util
    try:
        found = importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        found = False
    if not found:
        raise MissingExtra(f"{option} needs the Python package {module!r}: pip install 'landtools[{extra}]'")


def os_error_text(e: OSError) -> str:
    """An OSError as a tool says it: the path (or paths) and why."""
    where = [str(x) for x in (e.filename, e.filename2) if x is not None]
    why = e.strerror or str(e)
    return f"{' -> '.join(where)}: {why}" if where else why


def monitor() -> int:
    """The landmon console script."""
    return main(name="monitor")


def plot() -> int:
    """The landplot console script."""
    return main(name="plot")


def param() -> int:
    """The landparam console script."""
    return main(name="param")
