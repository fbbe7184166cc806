"""Where the landd checkout is: its spec/ (the source of truth) and gen/ (the generated DBC,
and build/ with the node and the replay harness).

The package reads the spec and the DBC of the checkout it runs from, never a copy of its
own, so a tool can never decode with another spec than the node was built from. Found, in
order: the folder above the package (a clone, or `pip install -e .`), then the current
folder and its parents (an installed package used inside a clone). Outside any checkout
the tools need --spec and --dbc, and say so.

LANDD_SPEC, LANDD_GEN and LANDD_BUILD, when set, name another spec/, gen/ and build/ (an
edited copy's, as make test-spec-edit builds them): the tools then read those, as the
node under test was built from them. --spec and --dbc still win."""
import os
from pathlib import Path
from typing import Optional


class NoCheckout(FileNotFoundError):
    pass


def _is_checkout(d: Path) -> bool:
    return (d / "spec" / "landd.yaml").is_file() and (d / "gen" / "landd.dbc").is_file()


def find_root(start: Optional[Path] = None) -> Optional[Path]:
    """The checkout's top folder, or None."""
    here = Path(__file__).resolve().parent.parent
    if start is None and _is_checkout(here):
        return here
    d = Path(start or Path.cwd()).resolve()
    for c in (d, *d.parents):
        if _is_checkout(c):
            return c
    return None


def root() -> Path:
    r = find_root()
    if r is None:
        raise NoCheckout(f"no landd checkout here ({Path.cwd()}) or above: run inside a clone of landd, "
                         "or give --spec DIR (spec/*.yaml) and --dbc FILE (gen/landd.dbc)")
    return r


def _folder(env: str, name: str) -> Path:
    return Path(os.environ[env]) if os.environ.get(env) else root() / name


def spec_dir(given: Optional[Path] = None) -> Path:
    return Path(given) if given is not None else _folder("LANDD_SPEC", "spec")


def dbc(given: Optional[Path] = None) -> Path:
    return Path(given) if given is not None else _folder("LANDD_GEN", "gen") / "landd.dbc"


def build(name: str) -> Path:
    """build/NAME of the checkout (the node, the replay harness)."""
    return _folder("LANDD_BUILD", "build") / name


def make_command(target: Path) -> list:
    """make building target (a build() path) from the folders the tools read: an edited
    copy's gen/ into its build/, not the checkout's."""
    return ["make", "-s", "-C", str(root()), f"BUILD={_folder('LANDD_BUILD', 'build')}",
            f"GEN={_folder('LANDD_GEN', 'gen')}", str(target)]
