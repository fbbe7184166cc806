"""The logs of a replay run: found in the folders given (recursively, as PX4's SD card keeps
them: log/2023-06-14/12_07_42.ulg), named by their path below the folder, shown safely, and
each given a results folder of its own that no name can turn into one of the run's files."""
import hashlib
import os

from ..display import shown  # noqa: F401  (the fleet's names are shown through it)

EXT = ".ulg"          # matched in any case: .ULG from a FAT card is the same log
LOGS_DIR = "logs"     # OUT/logs/<folder>/: the rows, apart from the run's own files in OUT
NAME_MAX = 255        # bytes in one file name (Linux)
KEPT_BYTES = 200      # of a name too long to be a folder name, before its hash


def is_log(file_name):
    return file_name.lower().endswith(EXT)


def _stem(file_name):
    return file_name[:-len(EXT)] if is_log(file_name) and len(file_name) > len(EXT) else file_name


def find(args):
    """[(name, path)] for the folders and files in args, in a stable order. A folder is walked
    (os.walk, not a glob: a folder named logs[1] is a folder); a log in it is named by its
    path below the folder, without the extension, "/" between the parts."""
    out = []
    for a in args:
        if os.path.isdir(a):
            found = []
            for d, dirs, files in os.walk(a):
                dirs.sort()
                rel = os.path.relpath(d, a)
                for f in sorted(files):
                    if is_log(f) and os.path.isfile(os.path.join(d, f)):
                        parts = ([] if rel == os.curdir else rel.split(os.sep)) + [_stem(f)]
                        found.append(("/".join(parts), os.path.join(d, f)))
            out.extend(found)
        else:
            out.append((_stem(os.path.basename(a)), a))
    return out


def folder(out, name):
    """OUT/logs/<one folder name made from name>: "%" and "/" written as %25 and %2F and a
    leading "." as %2E (so distinct names give distinct folders, none hidden, none "." or
    ".."); a name longer than a folder name may be is cut, with its hash after it."""
    comp = name.replace("%", "%25").replace("/", "%2F")
    if comp.startswith("."):
        comp = "%2E" + comp[1:]
    raw = os.fsencode(comp)
    if len(raw) > NAME_MAX:
        raw = raw[:KEPT_BYTES] + b"~" + hashlib.sha256(os.fsencode(name)).hexdigest()[:16].encode()
    return os.path.join(out, LOGS_DIR, os.fsdecode(raw))


def twice(logs):
    """{name: [path, ...]} of the names two different logs of the run would share (their
    results would overwrite each other's): the same path below two folders given, or x.ulg
    beside x.ULG. One file given twice is one log."""
    seen = {}
    for n, p in logs:
        seen.setdefault(n, {}).setdefault(os.path.realpath(p), p)
    return {n: list(ps.values()) for n, ps in seen.items() if len(ps) > 1}


def unique(logs):
    """logs less a file given a second time under the same name."""
    kept, seen = [], set()
    for n, p in logs:
        if (n, os.path.realpath(p)) not in seen:
            seen.add((n, os.path.realpath(p)))
            kept.append((n, p))
    return kept
