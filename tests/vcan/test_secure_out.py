"""landd's disarm and land_state outputs secured, as a consumer on the bus sees them: the
node built from the worked example of docs/security.md (the shipped spec with one line
added to each frame: tests/secoc/make_spec.py, make secout-node) flies the normal flight
with a provisioned key, and landtools.secure.OutputVerifier, a receiver written apart from
the C, judges every frame on vcan0 in the order the bus delivered them.

  - landd's own frames: every land_state (its authentication frame right behind it) and
    the disarm (authentication in the frame) accepted, each freshness value new; the
    node's exit summary counts as many signed.
  - then, sent onto the bus by the test as a device without the key would: a disarm
    signed with another key (refused: mac), the captured disarm again (refused:
    freshness), and a land_state whose payload, MAC or freshness has one bit flipped in
    transit (refused) followed by the genuine frame (accepted: a refused frame moved
    nothing) and that frame once more (refused: freshness). A bit flipped in transit means
    the consumer never sees the intact frame, so the last land_state pair of the flight is
    held back from the consumer and sent by the test in its place.
  - a node started without a key says so and sends its secured outputs bare: refused
    (layout), never a MAC that is not one.
"""
from __future__ import annotations

import contextlib
import os
import re
import secrets as pysecrets
import subprocess
import threading
import time
from pathlib import Path
from typing import List, Tuple

import can
import pytest
from test_scenarios import IFACE, ROOT, fly, report, running_nodes  # noqa: F401

from landtools import secure, spec as landspec
from landtools.codec import Codec

VARIANT = Path(os.environ.get("LANDD_SECOUT_DIR") or ROOT / "build" / "secout")
NODE = VARIANT / "build" / "landd"


@pytest.fixture(scope="module")
def vcodec():
    assert NODE.is_file() and os.access(NODE, os.X_OK), f"{NODE}: not built (make secout-node)"
    return Codec(landspec.load(VARIANT / "gen" / "landd.dbc", VARIANT / "spec"))


@pytest.fixture(scope="module")
def outputs():
    import yaml
    return secure.secured_outputs(yaml.safe_load((VARIANT / "spec" / "frames.yaml").read_text()))


class Raw:
    """Every frame of the secured outputs and their authentication frames, as received."""

    def __init__(self, ids):
        self.bus = can.Bus(interface="socketcan", channel=IFACE,
                           can_filters=[{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in sorted(ids)])
        self.frames: List[Tuple[float, int, bytes]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="raw", daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop.is_set():
            m = self.bus.recv(timeout=0.1)
            if m is not None and not m.is_error_frame and not m.is_remote_frame:
                self.frames.append((m.timestamp, m.arbitration_id, bytes(m.data)))

    def close(self):
        self._stop.set()
        self._thread.join(timeout=5)
        self.bus.shutdown()


def _ids(outputs):
    return set(outputs) | {o.lay.auth_id for o in outputs.values() if not o.in_frame}


def _keyed_node(tmp_path: Path, key: bytes = None) -> Path:
    """A wrapper that starts the variant node with a key store (none when key is None):
    running_nodes starts a binary with the flight's own arguments."""
    args = ""
    if key is not None:
        kf, store = tmp_path / "vehicle.key", tmp_path / "landd.key"
        kf.write_text(key.hex() + "\n")
        kf.chmod(0o600)
        r = subprocess.run([str(NODE), "--provision-key", str(kf), "--key-id", "1", "--key-store", str(store)],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        args = f" --key-store '{store}'"
    w = tmp_path / ("landd-keyed" if key is not None else "landd-keyless")
    w.write_text(f"#!/bin/sh\nexec '{NODE}'{args} \"$@\"\n")
    w.chmod(0o755)
    return w


@contextlib.contextmanager
def _fresh(raw: "Raw"):
    """Each flight flown (fly() flies a void one again) starts a recording of its own."""
    raw.frames = []
    yield


def _sign_disarm(key: bytes, o, payload: bytes, fv: int) -> bytes:
    return payload + secure.auth_frame(key, o.lay, o.frame_id, payload, fv)


def test_a_consumer_accepts_landds_secured_frames_and_refuses_forged_replayed_and_flipped_ones(
        tmp_path, vcodec, outputs):
    key = pysecrets.token_bytes(16)
    by_name = {o.name: o for o in outputs.values()}
    ls, dis = by_name["land_state"], by_name["disarm"]
    raw = Raw(_ids(outputs))
    try:
        gen = running_nodes(tmp_path, _keyed_node(tmp_path, key))
        start = next(gen)
        try:
            run = fly(start, vcodec, "normal", each=lambda: _fresh(raw))
        finally:
            gen.close()
        node = run.nodes[0]
        assert "output frame(s) secured by the spec: signed with the provisioned key" in node.stderr, node.stderr
        time.sleep(0.3)
        flight = list(raw.frames)
        # The last land_state pair is the one "flipped in transit": held back from the consumer.
        last = max(i for i, (_, fid, _) in enumerate(flight) if fid == ls.frame_id)
        assert flight[last + 1][1] == ls.lay.auth_id, "land_state's authentication frame does not follow it"
        held_payload, held_auth = flight[last][2], flight[last + 1][2]
        seen = flight[:last] + flight[last + 2:]
        disarms = [d for _, fid, d in flight if fid == dis.frame_id]
        assert len(disarms) == 1, f"{len(disarms)} disarm frames"
        genuine = disarms[0]
        consumer = secure.OutputVerifier.from_spec(key, VARIANT / "spec")
        verdicts = [v for _, fid, d in seen for v in consumer.feed(fid, d)]
        refused = [v for v in verdicts if not v.accepted]
        assert not refused, f"landd's own frames refused: {refused[:3]}"
        n_ls = sum(1 for v in verdicts if v.frame == "land_state")
        assert n_ls >= 5 and sum(1 for v in verdicts if v.frame == "disarm") == 1, verdicts
        fvs = [v.fv for v in verdicts if v.frame == "land_state"]
        assert fvs == sorted(set(fvs)), "land_state's freshness values not strictly increasing"
        assert f"secured outputs: {n_ls + 2} signed" in node.stderr, node.stderr  # + the held pair, + disarm

        # What the test sends: a device on the bus without the key.
        d_fv = consumer.last["disarm"]
        ls_auth = bytearray(held_auth)
        attacks = [
            ("forged disarm", [(dis.frame_id, _sign_disarm(pysecrets.token_bytes(16), dis, genuine[:dis.dlc],
                                                          d_fv + 1))], "mac"),
            ("replayed disarm", [(dis.frame_id, genuine)], "freshness"),
            ("payload bit flipped", [(ls.frame_id, bytes([held_payload[0] ^ 0x04]) + held_payload[1:]),
                                     (ls.lay.auth_id, held_auth)], "mac"),
            ("MAC bit flipped", [(ls.frame_id, held_payload),
                                 (ls.lay.auth_id, bytes(ls_auth[:-1]) + bytes([ls_auth[-1] ^ 0x80]))], "mac"),
            ("freshness bit flipped", [(ls.frame_id, held_payload),
                                       (ls.lay.auth_id, bytes(ls_auth[:1]) + bytes([ls_auth[1] ^ 0x01])
                                        + bytes(ls_auth[2:]))], None),
            ("the genuine frame", [(ls.frame_id, held_payload), (ls.lay.auth_id, held_auth)], "accepted"),
            ("the genuine frame replayed", [(ls.frame_id, held_payload), (ls.lay.auth_id, held_auth)], "freshness"),
        ]
        n_before = len(raw.frames)
        bus = can.Bus(interface="socketcan", channel=IFACE)
        try:
            for _, frames, _ in attacks:
                for fid, data in frames:
                    bus.send(can.Message(arbitration_id=fid, data=data, is_extended_id=False))
                    time.sleep(0.01)
        finally:
            bus.shutdown()
        deadline = time.monotonic() + 5
        want = sum(len(f) for _, f, _ in attacks)
        while len(raw.frames) - n_before < want and time.monotonic() < deadline:
            time.sleep(0.05)
        on_bus = raw.frames[n_before:]
        assert len(on_bus) == want, f"{len(on_bus)} of the {want} frames sent came back from the bus"
        got = [v for _, fid, d in on_bus for v in consumer.feed(fid, d)]
        assert len(got) == len(attacks), got
        lines = []
        for (what, _, expect), v in zip(attacks, got):
            outcome = "accepted" if v.accepted else v.cause
            lines.append(f"{what}: {outcome}")
            if expect is None:      # a flipped freshness bit: too far ahead or a wrong MAC, never accepted
                assert not v.accepted, what
            else:
                assert outcome == expect, f"{what}: {outcome}, expected {expect}"
        report("secure_out", "\n".join(lines))
    finally:
        raw.close()


def test_a_node_without_a_key_says_so_and_its_secured_frames_are_refused(tmp_path, vcodec, outputs):
    raw = Raw(_ids(outputs))
    try:
        gen = running_nodes(tmp_path, _keyed_node(tmp_path, None))
        start = next(gen)
        try:
            node = start(())
            ls_id = next(i for i, o in outputs.items() if o.name == "land_state")
            deadline = time.monotonic() + 30
            while not any(fid == ls_id for _, fid, _ in raw.frames) and time.monotonic() < deadline:
                assert node.alive(), node.stderr
                time.sleep(0.05)
            time.sleep(1.5)     # a periodic land_state more
            assert node.stop() == 0, node.stderr
        finally:
            gen.close()
        time.sleep(0.3)         # the capture thread has read the node's last frames
        assert "sent WITHOUT authentication (no usable key)" in node.stderr, node.stderr
        consumer = secure.OutputVerifier.from_spec(pysecrets.token_bytes(16), VARIANT / "spec")
        verdicts = [v for _, fid, d in raw.frames for v in consumer.feed(fid, d)] + consumer.flush()
        assert verdicts and all(not v.accepted and v.cause == "layout" for v in verdicts), verdicts
        assert not any(fid in {o.lay.auth_id for o in outputs.values() if not o.in_frame} for _, fid, _ in raw.frames)
        m = re.search(r"secured outputs: (\d+) signed; sent unsigned: (\d+) no-key", node.stderr)
        assert m and m.group(1) == "0" and int(m.group(2)) == len(verdicts), node.stderr
    finally:
        raw.close()
