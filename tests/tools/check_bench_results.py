"""make test-bench: the RESULTS.md that `bench/run --no-vcan` wrote has a measured row for every
figure it ran (1, 2, 5, the Cortex-M4 section and the secured sets' section, 7), so a part that stopped measuring fails."""
import re
import sys

# The rows each figure must have, as bench/run and bench/m4/run title them.
REQUIRED = {
    "1": ["mc instr/step (flight.py normal", "mc core / hand-written (scripted)"],
    "2": ["flash, core + mc tables (Cortex-M4", "flash, core + mc tables + frame codecs", "RAM per detector"],
    "5": ["generator wall time", "generator determinism"],
    "M4": ["mc instr/step, Cortex-M4", "flash, core + mc tables (landd_init", "whole node, one vehicle",
           "per-frame intake, node_handle_frame() instr/frame vs hand-written decode", "DroneCAN flash",
           "DroneCAN RAM", "DroneCAN per-frame intake"],
    "7": ["CMAC per secured frame (one AES block), Cortex-M4", "CMAC per secured frame (one AES block), host",
          "a secured set on the node", "flash / RAM added by the secured sets", "bus load added at the default rates"],
}


def main(path):
    text = open(path, encoding="utf-8").read()
    rows = [l.split("|")[1:-1] for l in text.splitlines() if re.match(r"^\| (\d|M4) \|", l)]
    problems = []
    for fig, titles in REQUIRED.items():
        for t in titles:
            hits = [r for r in rows if r[0].strip() == fig and r[1].strip().startswith(t)]
            if not hits:
                problems.append(f"figure {fig}: no row '{t}'")
            elif any((not r[2].strip()) or re.search(r"not measured|skipped|\?", r[2]) for r in hits):
                problems.append(f"figure {fig}: row '{t}' has no measured figure")
    for p in problems:
        print(f"{path}: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
