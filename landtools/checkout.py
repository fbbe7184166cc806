"""Where the tools find what they need from landd: the spec (spec/*.yaml, the source of
truth), the generated DBC (gen/landd.dbc) and the offline harness (build/replay).

Found, in order:
  1. --spec DIR and --dbc FILE, when given;
  2. LANDD_SPEC, LANDD_GEN and LANDD_BUILD, when set: another spec/, gen/ and build/ (an
     edited copy's, as make test-spec-edit builds them);
  3. LANDD_ROOT, when set: the landd clone to use (its spec/, gen/ and build/) - the one
     setting a user needs (named in every command's --help);
  4. the landd clone the package sits in (`pip install -e .`), then the current folder
     and its parents (an installed package used inside a clone), so that inside a clone
     the tools decode with the spec the node there was built from;
  5. the copy the package carries (landtools/_data, copied in when the wheel is built:
     the spec, the DBC and the C sources of build/replay, which is compiled with the
     system's C compiler on first use into a cache folder, see harness()).
"""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import List, Optional

ROOT_VAR = "LANDD_ROOT"
# What every command's --help ends with (argparse epilog).
HELP = (f"Outside a landd clone the commands use the spec, DBC and harness sources shipped in the package; "
        f"{ROOT_VAR}=DIR uses the landd clone DIR instead (its spec/, gen/ and build/).")
DATA = Path(__file__).resolve().parent / "_data"


class NoCheckout(FileNotFoundError):
    pass


def _is_checkout(d: Path) -> bool:
    return (d / "spec" / "landd.yaml").is_file() and (d / "gen" / "landd.dbc").is_file()


def find_root(start: Optional[Path] = None) -> Optional[Path]:
    """The checkout's top folder (LANDD_ROOT, the package's clone, the current folder or
    a parent), or None."""
    if start is None and os.environ.get(ROOT_VAR):
        given = Path(os.environ[ROOT_VAR]).expanduser().resolve()
        if not _is_checkout(given):
            raise NoCheckout(f"{ROOT_VAR}={os.environ[ROOT_VAR]}: not a landd clone (no spec/landd.yaml "
                             "and gen/landd.dbc there); unset it or name the top folder of a clone")
        return given
    here = Path(__file__).resolve().parent.parent
    if start is None and _is_checkout(here):
        return here
    d = Path(start or Path.cwd()).resolve()
    for c in (d, *d.parents):
        if _is_checkout(c):
            return c
    return None


def shipped() -> Optional[Path]:
    """The spec and sources the installed package carries, or None (a clone, not built)."""
    return DATA if _is_checkout(DATA) else None


def root() -> Path:
    """The landd clone (find_root); else the package's own copy; else NoCheckout."""
    r = find_root() or shipped()
    if r is None:
        raise NoCheckout(f"no landd clone here ({Path.cwd()}) or above, and this landtools carries no spec "
                         f"(not installed from a wheel): set {ROOT_VAR}=DIR to a landd clone, "
                         "or give --spec DIR (spec/*.yaml) and --dbc FILE (gen/landd.dbc)")
    return r


def clone() -> Path:
    """A real landd clone (for what only a clone has: make, scripts/with-vcan, git)."""
    r = find_root()
    if r is None:
        raise NoCheckout(f"this needs a landd clone (make, scripts/): none here ({Path.cwd()}) or above; "
                         f"set {ROOT_VAR}=DIR to one")
    return r


def _folder(env: str, name: str) -> Path:
    return Path(os.environ[env]) if os.environ.get(env) else root() / name


def spec_dir(given: Optional[Path] = None) -> Path:
    return Path(given) if given is not None else _folder("LANDD_SPEC", "spec")


def dbc(given: Optional[Path] = None) -> Path:
    return Path(given) if given is not None else _folder("LANDD_GEN", "gen") / "landd.dbc"


def build(name: str) -> Path:
    """build/NAME of the checkout (the node, the replay harness). The installed package's
    harness: harness()."""
    if not os.environ.get("LANDD_BUILD") and find_root() is None and shipped() is not None:
        if name == "replay":
            return harness_path()
        if name == "replay-results":
            return Path.cwd() / "replay-results"
    return _folder("LANDD_BUILD", "build") / name


def make_command(target: Path) -> list:
    """make building target (a build() path) from the folders the tools read: an edited
    copy's gen/ into its build/, not the checkout's."""
    return ["make", "-s", "-C", str(clone()), f"BUILD={_folder('LANDD_BUILD', 'build')}",
            f"GEN={_folder('LANDD_GEN', 'gen')}", str(target)]


# --- the installed package's harness ---------------------------------------------------
# The C sources of build/replay travel in the wheel (a compiled binary would tie the wheel
# to one platform and C library); they are compiled once per source set, with the flags
# of the Makefile's build, into the user's cache folder.

# build/replay's portable folders (as mk/ builds it); the Linux one adds its files but main.c
# and socketcan.c, and tools/ its replay.c.
PORTABLE_SOURCES = ("runtime/core", "runtime/node", "runtime/dronecan", "runtime/host", "gen")


def _sources(base: Path) -> List[Path]:
    linux = [p for p in sorted((base / "runtime" / "linux").glob("*.c")) if p.name not in ("main.c", "socketcan.c")]
    portable = [p for d in PORTABLE_SOURCES for p in sorted((base / d).glob("*.c"))]
    return linux + portable + sorted((base / "tools").glob("*.c"))


def harness_path() -> Path:
    base = shipped()
    h = hashlib.sha256()
    for p in sorted(base.rglob("*.[ch]")):
        h.update(str(p.relative_to(base)).encode() + b"\0" + p.read_bytes())
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "landtools" / h.hexdigest()[:16] / "replay"


def build_harness(out: Path, quiet: bool = False) -> Path:
    """Compile the shipped sources into out (whole or not at all). Raises NoCheckout with
    what to install or set when there is no C compiler or the build fails."""
    base = shipped()
    cc = shutil.which(os.environ["CC"]) if os.environ.get("CC") else \
        (shutil.which("cc") or shutil.which("gcc") or shutil.which("clang"))
    if not cc:
        raise NoCheckout("build/replay (the node's logic, run offline) is compiled from the C sources in the "
                         "package on first use, and no C compiler was found: install one (Debian: apt-get install "
                         f"gcc; or set CC), or set {ROOT_VAR}=DIR to a landd clone with build/replay built")
    inc = [f"-I{base / d}" for d in (*PORTABLE_SOURCES, "runtime/linux", "tools")]
    flags = ["-std=c11", "-O2", *inc]
    if not quiet:
        print(f"landtools: compiling the replay harness from the package's C sources into {out} (once)",
              file=sys.stderr, flush=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
        objs = []
        for i, src in enumerate(_sources(base)):
            obj = Path(tmp) / f"{i}-{src.stem}.o"
            # The Linux files want POSIX and GNU declarations (as mk/linux.mk builds them).
            extra = ["-D_GNU_SOURCE"] if src.parent.name == "linux" else []
            cmd = [cc, *flags, *extra, "-c", str(src), "-o", str(obj)]
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                raise NoCheckout(f"compiling the replay harness failed ({cc}, {src.name}): "
                                 f"{(r.stderr.strip().splitlines() or ['?'])[0]}; set {ROOT_VAR}=DIR to a landd clone "
                                 "with build/replay built instead")
            objs.append(str(obj))
        exe = Path(tmp) / "replay"
        r = subprocess.run([cc, *objs, "-lm", "-o", str(exe)], capture_output=True, text=True)
        if r.returncode != 0:
            raise NoCheckout(f"linking the replay harness failed ({cc}): {r.stderr.strip()}")
        os.replace(exe, out)
    return out


def replay_harness() -> Path:
    """build/replay, built when missing: by make in a clone, from the package's sources
    when installed."""
    path = build("replay")
    if path.exists():
        return path
    if not os.environ.get("LANDD_BUILD") and find_root() is None and shipped() is not None:
        return build_harness(path)
    r = subprocess.run(make_command(path))
    if r.returncode != 0 or not path.exists():
        raise NoCheckout(f"{path} is missing and could not be built (make {path.name} in the clone)")
    return path
