"""landtools key: the keys of secured parameter sets (docs/security.md).

    landtools key generate vehicle.key                      # a random 128-bit key, mode 0600
    landtools key provision vehicle.key --key-id 1 --key-store /var/lib/landd/key.store

generate writes a new key file (never over an existing one). provision writes the key into
a node's key store file (what landd --key-store reads; the same as landd --provision-key),
atomically, mode 0600: offline, never over the bus. Provisioning the key already there
keeps its freshness counters; another key needs another key ID (rotation). The key ID must
be the spec's param_protocol.secure key_id for the node to accept sets. Exit status: 0 done,
2 refused (the reason on one line)."""
import argparse
import sys
from pathlib import Path

from .. import secure


def main(argv=None):
    ap = argparse.ArgumentParser(prog="landtools key", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    g = sub.add_parser("generate", help="a new random key file (mode 0600)")
    g.add_argument("file", type=Path)
    p = sub.add_parser("provision", help="a key file's key into a node's key store file")
    p.add_argument("file", type=Path, help="the key file")
    p.add_argument("--key-id", type=int, required=True, help="0..255, the spec's key_id")
    p.add_argument("--key-store", type=Path, required=True, help="the node's key store file (landd --key-store)")
    a = ap.parse_args(argv)
    try:
        if a.cmd == "generate":
            secure.generate(a.file)
            print(f"landtools key: new key in {a.file} (mode 0600); keep it as you would a password", file=sys.stderr)
        else:
            print(f"landtools key: {secure.provision(a.file, a.key_id, a.key_store)}", file=sys.stderr)
    except (secure.SecureError, OSError) as e:
        print(f"landtools key: {e}", file=sys.stderr)
        return 2
    return 0
