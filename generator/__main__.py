"""python3 -m generator [--spec DIR] [--out DIR] [--check]"""
import argparse
import sys

from . import VERSION
from .errors import SpecError, SpecErrors
from .model import load_spec
from .render import differences, render, write_all


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m generator", description="Render gen/ from spec/.")
    ap.add_argument("--spec", default="spec", help="spec folder (default: spec)")
    ap.add_argument("--out", default="gen", help="output folder (default: gen)")
    ap.add_argument("--check", action="store_true", help="only report whether --out is up to date")
    ap.add_argument("--version", action="version", version=f"landd generator {VERSION}")
    args = ap.parse_args(argv)
    try:
        files = render(load_spec(args.spec))
    except SpecErrors as e:
        for err in e.errors:
            print(err, file=sys.stderr)
        print(f"generator: {len(e.errors)} error(s); {args.out}/ left unchanged", file=sys.stderr)
        return 1
    except SpecError as e:
        print(e, file=sys.stderr)
        print(f"generator: 1 error; {args.out}/ left unchanged", file=sys.stderr)
        return 1
    if args.check:
        stale = differences(files, args.out)
        if stale:
            print(f"generator: {args.out}/ is stale ({', '.join(stale)}): run `make gen` and commit",
                  file=sys.stderr)
            return 1
        return 0
    write_all(files, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
