"""landtools' side of secured parameter sets (landtools/secure.py, landtools key, landtools
param --key-file) against the node's C: the node loop with the Linux key store
(tests/secoc/secure_node_harness.c, SECURE_HARNESS) and build/landd --provision-key.

The harness answers each frame it is given with the frames the node sent, so the client
runs over a bus object that is the harness: a correct signed set is applied and its signed
reply accepted; a wrong key, a replay (after the node restarts too), a forged or replayed
reply, a missing key on either side are each refused, and counted by the node."""
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from landtools import paramclient, secure, spec as landspec
from landtools.commands import key as key_cmd, param as param_cmd

ROOT = Path(__file__).resolve().parents[2]
HARNESS = os.environ.get("SECURE_HARNESS", str(ROOT / "build" / "tests" / "secure_node_harness"))
LANDD = os.environ.get("LANDD", str(ROOT / "build" / "landd"))
# docs/security.md's layout, which the harness uses when the shipped spec secures nothing.
EXAMPLE = {"set_request": {"key_id": 1, "mac_bits": 32, "freshness_bits": 24, "window": 65535,
                           "placement": "following", "auth_id": 0x1A2},
           "set_reply": {"key_id": 1, "mac_bits": 32, "freshness_bits": 24, "window": 65535,
                         "placement": "following", "auth_id": 0x1A3}}


@pytest.fixture
def spec(tmp_path):
    s = landspec.load()
    if s.param_protocol.get("secure"):
        return s
    d = tmp_path / "spec"
    shutil.copytree(s.spec_dir, d)
    y = yaml.safe_load((d / "frames.yaml").read_text())
    y["param_protocol"]["secure"] = EXAMPLE
    (d / "frames.yaml").write_text(yaml.safe_dump(y, sort_keys=False))
    return landspec.load(s.dbc, d)


class Msg:
    def __init__(self, arbitration_id, data):
        self.arbitration_id, self.data, self.is_extended_id = arbitration_id, bytes(data), False


class HarnessBus:
    """python-can's send/recv over the harness: what the node sends in answer is queued.
    tamper(id, data) may change or drop (None) a frame from the node; every frame the
    client sent is kept in .sent (to replay)."""

    def __init__(self, store, tamper=None):
        assert os.access(HARNESS, os.X_OK), f"{HARNESS} missing: make test-secoc builds it"
        self.p = subprocess.Popen([HARNESS, str(store)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, text=True)
        self.queue, self.sent, self.tamper = [], [], tamper

    def send(self, m):
        self.sent.append((m.arbitration_id, bytes(m.data)))
        self.inject(m.arbitration_id, bytes(m.data))

    def inject(self, fid, data):
        self.p.stdin.write(f"{fid:X} {data.hex() or '00'}\n")
        self.p.stdin.flush()
        line = self.p.stdout.readline().strip()
        for item in ([] if line == "-" else line.split()):
            i, h = item.split(":")
            i, d = int(i, 16), bytes.fromhex(h)
            if self.tamper:
                d = self.tamper(i, d)
            if d is not None:
                self.queue.append(Msg(i, d))

    def recv(self, timeout=None):
        return self.queue.pop(0) if self.queue else None

    def close(self):
        """The node's counts at the end: {"accepted": n, "mac": n, ..., "COM_DISARM_LAND": v}."""
        out, err = self.p.communicate(timeout=10)
        w = out.split()
        return {w[i]: float(w[i + 1]) for i in range(0, len(w), 2)}, err


@pytest.fixture
def keys(tmp_path):
    k = tmp_path / "vehicle.key"
    assert key_cmd.main(["generate", str(k)]) == 0
    store = tmp_path / "node.keystore"
    assert key_cmd.main(["provision", str(k), "--key-id", "1", "--key-store", str(store)]) == 0
    return k, store


@pytest.fixture(autouse=True)
def quick(monkeypatch):
    monkeypatch.setattr(paramclient, "REPLY_TIMEOUT_S", 0.01)


def test_generate_writes_a_private_random_key_and_never_over_one(tmp_path, capsys):
    k = tmp_path / "a.key"
    assert key_cmd.main(["generate", str(k)]) == 0
    assert stat.S_IMODE(k.stat().st_mode) == 0o600
    text = k.read_text()
    assert len(text.strip()) == 32 and len(secure.read_key(k)) == 16
    assert key_cmd.main(["generate", str(k)]) == 2 and "exists" in capsys.readouterr().err
    assert k.read_text() == text
    assert key_cmd.main(["generate", str(tmp_path / "b.key")]) == 0
    assert secure.read_key(tmp_path / "b.key") != secure.read_key(k)
    k.chmod(0o644)
    with pytest.raises(secure.SecureError, match="mode 644"):
        secure.read_key(k)


def test_landtools_and_landd_provision_the_same_store(keys, tmp_path, capsys):
    k, store = keys
    assert stat.S_IMODE(store.stat().st_mode) == 0o600
    other = tmp_path / "landd.keystore"
    r = subprocess.run([LANDD, "--provision-key", str(k), "--key-id", "1", "--key-store", str(other)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert other.read_bytes() == store.read_bytes() and stat.S_IMODE(other.stat().st_mode) == 0o600
    assert secure.decode_slot(store.read_bytes()) == (secure.read_key(k), 1, 0, 0)
    # Another key under the same ID: refused by both, the store unchanged.
    k2 = tmp_path / "new.key"
    secure.generate(k2)
    before = store.read_bytes()
    assert key_cmd.main(["provision", str(k2), "--key-id", "1", "--key-store", str(store)]) == 2
    assert "new --key-id" in capsys.readouterr().err
    r = subprocess.run([LANDD, "--provision-key", str(k2), "--key-id", "1", "--key-store", str(other)],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "new --key-id" in r.stderr and other.read_bytes() == before
    # Rotation: a new key ID, counters from 0.
    assert key_cmd.main(["provision", str(k2), "--key-id", "2", "--key-store", str(store)]) == 0
    assert secure.decode_slot(store.read_bytes())[:2] == (secure.read_key(k2), 2)


def test_landd_provision_key_refuses_bad_input(tmp_path):
    bad = tmp_path / "bad.key"
    bad.write_text("not a key\n")
    bad.chmod(0o600)
    cases = [(["--provision-key", str(bad), "--key-id", "1", "--key-store", str(tmp_path / "s")], 1, "not a key file"),
             (["--provision-key", str(bad), "--key-store", str(tmp_path / "s")], 2, "needs --key-id"),
             (["--provision-key", str(bad), "--key-id", "1"], 2, "needs --key-store"),
             (["--provision-key", str(bad), "--key-id", "256", "--key-store", "s"], 2, "0..255"),
             (["--iface", "vcan0", "--key-id", "1"], 2, "--key-id is for --provision-key")]
    for args, rc, why in cases:
        r = subprocess.run([LANDD, *args], capture_output=True, text=True)
        assert r.returncode == rc and why in r.stderr and len(r.stderr.splitlines()) == 1, (args, r.stderr)
    assert not (tmp_path / "s").exists()
    # A key store others may read is refused, not used.
    k = tmp_path / "k"
    secure.generate(k)
    s = tmp_path / "open.keystore"
    s.write_bytes(secure.encode_slot(secure.read_key(k), 1))
    s.chmod(0o644)
    r = subprocess.run([LANDD, "--provision-key", str(k), "--key-id", "1", "--key-store", str(s)],
                       capture_output=True, text=True)
    assert r.returncode == 1 and "chmod 600" in r.stderr


def _set(spec, bus, key_file, value=3.5):
    return paramclient.Client(bus, spec, key_file).set("COM_DISARM_LAND", value)


def test_a_signed_set_is_applied_and_its_signed_reply_accepted(spec, keys):
    k, store = keys
    bus = HarnessBus(store)
    r = _set(spec, bus, k, 3.5)
    assert r.ok and r.value == 3.5
    assert _set(spec, bus, k, 4.0).value == 4.0
    counts, err = bus.close()
    assert "key loaded" in err
    assert counts["accepted"] == 2 and counts["COM_DISARM_LAND"] == 4.0
    assert sum(counts[c] for c in ("mac", "freshness", "no_key", "layout", "store")) == 0
    # The node saved its counters: the store moved on, still private.
    assert secure.decode_slot(store.read_bytes())[2] >= 2 and stat.S_IMODE(store.stat().st_mode) == 0o600


def test_a_wrong_key_is_refused_and_counted(spec, keys, tmp_path):
    _, store = keys
    wrong = tmp_path / "wrong.key"
    secure.generate(wrong)
    bus = HarnessBus(store)
    with pytest.raises(paramclient.ProtocolError, match="no authenticated reply"):
        _set(spec, bus, wrong)
    counts, _ = bus.close()
    assert counts["mac"] == paramclient.RETRIES and counts["accepted"] == 0
    assert counts["COM_DISARM_LAND"] == float(spec.params["COM_DISARM_LAND"]["default"])


def test_replays_are_refused_in_the_session_and_after_the_node_restarts(spec, keys):
    k, store = keys
    bus = HarnessBus(store)
    assert _set(spec, bus, k, 3.5).ok
    captured = list(bus.sent)
    for fid, data in captured:
        bus.inject(fid, data)
    assert bus.queue == []                     # no reply to a replay
    counts, _ = bus.close()
    assert counts["freshness"] == 1 and counts["accepted"] == 1
    again = HarnessBus(store)                  # the node restarted: the same key store
    for fid, data in captured:
        again.inject(fid, data)
    assert again.queue == []
    counts, _ = again.close()
    assert counts["freshness"] == 1 and counts["accepted"] == 0
    # Provisioning the same key again (either tool) keeps the counters: the replay stays refused.
    for cmd in ([LANDD, "--provision-key", str(k), "--key-id", "1", "--key-store", str(store)],
                [sys.executable, "-m", "landtools", "key", "provision", str(k), "--key-id", "1", "--key-store", str(store)]):
        assert subprocess.run(cmd, capture_output=True, cwd=ROOT).returncode == 0
        bus = HarnessBus(store)
        for fid, data in captured:
            bus.inject(fid, data)
        counts, _ = bus.close()
        assert counts["freshness"] == 1 and counts["accepted"] == 0, cmd


def test_a_sender_restart_continues_ahead_of_what_it_sent(spec, keys):
    k, store = keys
    bus = HarnessBus(store)
    assert _set(spec, bus, k, 3.5).ok
    first = secure.decode_slot(store.read_bytes())[2]
    # A new run of the tool (a new Sender from the state file) is ahead, never behind.
    assert _set(spec, bus, k, 4.0).ok
    counts, _ = bus.close()
    assert counts["accepted"] == 2 and counts["freshness"] == 0
    assert secure.decode_slot(store.read_bytes())[2] >= first + secure.FRESH_BLOCK - 1
    # A lost state file would reuse values: the node refuses them (and the tool says no reply).
    (k.parent / (k.name + ".fresh")).unlink()
    bus = HarnessBus(store)
    with pytest.raises(paramclient.ProtocolError):
        _set(spec, bus, k, 5.0)
    counts, _ = bus.close()
    assert counts["freshness"] == paramclient.RETRIES and counts["accepted"] == 0
    assert counts["COM_DISARM_LAND"] == float(spec.params["COM_DISARM_LAND"]["default"])   # nothing applied


def test_a_forged_or_replayed_reply_is_not_believed(spec, keys):
    k, store = keys
    lay = secure.layouts(spec.param_protocol)["set_reply"]

    def flip_mac(i, d):
        return d[:-1] + bytes([d[-1] ^ 1]) if i == lay.auth_id else d
    bus = HarnessBus(store, tamper=flip_mac)
    with pytest.raises(paramclient.ProtocolError, match="no authenticated reply"):
        _set(spec, bus, k)
    bus.close()
    # A genuine reply accepted once is not accepted again (its freshness is spent).
    bus = HarnessBus(store)
    assert _set(spec, bus, k, 3.5).ok
    seen = []

    def record(i, d):
        seen.append(Msg(i, d))
        return d
    bus.tamper = record
    assert _set(spec, bus, k, 3.75).ok
    c = paramclient.Client(bus, spec, k)
    bus.queue.clear()
    bus.tamper = lambda i, d: None             # the node says nothing; an attacker replays the last reply
    real_send = bus.send

    def send_then_replay(m):
        real_send(m)
        if m.arbitration_id == lay.auth_id - 1 and len(seen) >= 2:
            bus.queue.extend(seen[-2:])
    bus.send = send_then_replay
    with pytest.raises(paramclient.ProtocolError):
        c.set("COM_DISARM_LAND", 3.75)
    bus.close()


def test_a_node_without_a_key_answers_no_key_and_the_tool_says_why(spec, tmp_path, keys):
    k, _ = keys
    bus = HarnessBus(tmp_path / "none.keystore")
    c = paramclient.Client(bus, spec, k)
    r = c.set("COM_DISARM_LAND", 3.5)
    assert r.status == "no_key" and "no key provisioned" in c.explain(r, 3.5)
    counts, err = bus.close()
    assert "key none" in err and counts["no_key"] == 1 and counts["accepted"] == 0


def test_landparam_needs_a_key_file_for_sets_of_a_secured_spec(spec, tmp_path, capsys, keys):
    args = ["-i", "virtual", "-c", "nobody", "--spec", str(spec.spec_dir), "--dbc", str(spec.dbc)]
    assert param_cmd.main([*args, "set", "COM_DISARM_LAND", "3"]) == 2
    assert "give --key-file" in capsys.readouterr().err
    assert param_cmd.main([*args, "--key-file", str(tmp_path / "missing.key"), "set", "COM_DISARM_LAND", "3"]) == 2
    assert "no such key file" in capsys.readouterr().err
    plain = landspec.load()
    if not plain.param_protocol.get("secure"):
        with pytest.raises(secure.SecureError, match="does not secure"):
            paramclient.Client(None, plain, keys[0])


def _startup_line(args):
    """landd's line about secured sets at start-up (it comes before the bus is opened)."""
    import signal
    p = subprocess.Popen([LANDD, "--iface", "nosuch0", *args], stderr=subprocess.PIPE, text=True)
    try:
        for line in p.stderr:
            if "parameter sets" in line or "key ID" in line:
                return line
        return ""
    finally:
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
        p.wait(timeout=10)


def test_landd_says_at_start_up_whether_sets_can_be_accepted(keys, tmp_path):
    assert landspec.load().param_protocol.get("secure"), "the shipped spec secures sets (issue 24)"
    k, store = keys
    assert "no --key-store is given: every set will be refused (no_key)" in _startup_line([])
    assert "key ID 1 provisioned" in _startup_line(["--key-store", str(store)])
    assert "holds no usable key: every set will be refused" in _startup_line(["--key-store", str(tmp_path / "none")])
    store.chmod(0o640)
    assert "chmod 600" in _startup_line(["--key-store", str(store)])
    other = tmp_path / "id2.keystore"
    assert key_cmd.main(["provision", str(k), "--key-id", "2", "--key-store", str(other)]) == 0
    assert "key ID 2, but the spec's sets use key ID 1" in _startup_line(["--key-store", str(other)])
