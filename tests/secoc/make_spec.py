"""Writes a copy of the spec with landd's disarm and land_state outputs secured: the worked
example of docs/security.md, one line added to each frame and nothing else, for the tests
of the secured outputs (make secout-node, tests/vcan/test_secure_out.py).

    python3 tests/secoc/make_spec.py SPEC_DIR OUT_DIR

A text edit, not a YAML round trip, so that the copy differs from SPEC_DIR by exactly the
lines a user adds (tests/generator/test_secure_out_spec.py checks docs/security.md shows
these very lines)."""
import shutil
import sys
from pathlib import Path

# frame -> the line added after its `send:` line (4 spaces in, as the frame's keys)
LINES = {
    "land_state": "    secure: {key_id: 1, mac_bits: 32, freshness_bits: 24, window: 65535, placement: following, "
                  "auth_id: 0x18A}",
    "disarm": "    secure: {key_id: 1, mac_bits: 32, freshness_bits: 8, window: 255, placement: in_frame}",
}


def edit(text):
    lines, out, frame = text.split("\n"), [], None
    done = set()
    for line in lines:
        out.append(line)
        if line.startswith("  ") and not line.startswith("   ") and line.rstrip().endswith(":"):
            frame = line.strip()[:-1]
        if frame in LINES and frame not in done and line.startswith("    send:"):
            out.append(LINES[frame])
            done.add(frame)
    missing = set(LINES) - done
    if missing:
        raise SystemExit(f"make_spec.py: no `send:` line found for {', '.join(sorted(missing))}")
    return "\n".join(out)


def main(argv):
    if len(argv) != 3:
        print("usage: make_spec.py SPEC_DIR OUT_DIR", file=sys.stderr)
        return 2
    src, out = Path(argv[1]), Path(argv[2])
    tmp = out.with_name(out.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(src, tmp)
    (tmp / "frames.yaml").write_text(edit((src / "frames.yaml").read_text()))
    shutil.rmtree(out, ignore_errors=True)
    tmp.rename(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
