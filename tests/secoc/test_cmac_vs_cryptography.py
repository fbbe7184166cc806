"""landd's portable AES-128-CMAC (runtime/core/landd_cmac.c) against the `cryptography`
package's (OpenSSL's), an implementation that is not the project's: thousands of random
keys and messages, every length from empty to several blocks (the complete/padded last
block and the block boundaries are where CMAC implementations go wrong).

CMAC_HARNESS names the C harness (make test-secoc builds it); CMAC_SAMPLES how many."""
import os
import random
import subprocess

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
HARNESS = os.environ.get("CMAC_HARNESS", os.path.join(ROOT, "build", "tests", "cmac_harness"))
SAMPLES = int(os.environ.get("CMAC_SAMPLES", "5000"))

from cryptography.hazmat.primitives import cmac
from cryptography.hazmat.primitives.ciphers import algorithms


def _reference(key, msg):
    c = cmac.CMAC(algorithms.AES(key))
    c.update(msg)
    return c.finalize()


def _harness(pairs):
    assert os.access(HARNESS, os.X_OK), f"{HARNESS} missing: make test-secoc builds it"
    lines = "".join(f"{k.hex()} {m.hex() or '-'}\n" for k, m in pairs)
    r = subprocess.run([HARNESS], input=lines, capture_output=True, text=True, check=True)
    return [bytes.fromhex(l) for l in r.stdout.splitlines()]


def test_random_keys_and_messages_match_cryptography():
    rng = random.Random(0x5EC0C)
    pairs = []
    for i in range(SAMPLES):
        # every length 0..80 in turn (around 0, 16, 32, 48, 64), then some long ones
        n = i % 81 if i % 10 else rng.randrange(0, 1024)
        pairs.append((rng.randbytes(16), rng.randbytes(n)))
    got = _harness(pairs)
    assert len(got) == len(pairs)
    bad = [(k.hex(), m.hex()) for (k, m), g in zip(pairs, got) if g != _reference(k, m)]
    assert not bad, f"{len(bad)} of {len(pairs)} differ, first: {bad[0]}"


def test_secured_frame_sized_messages_match():
    """The lengths a secured frame's MAC covers: data ID + payload + freshness, 7..14 bytes."""
    rng = random.Random(24)
    pairs = [(rng.randbytes(16), rng.randbytes(rng.randrange(7, 15))) for _ in range(SAMPLES // 5)]
    for (k, m), g in zip(pairs, _harness(pairs)):
        assert g == _reference(k, m), (k.hex(), m.hex())


def test_harness_refuses_a_malformed_line():
    r = subprocess.run([HARNESS], input="00 11\n", capture_output=True, text=True)
    assert r.returncode == 2
