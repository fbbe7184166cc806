"""The sender's side of secured parameter sets (docs/security.md, runtime/node/param_secure.h):
key files, the key store blob a node reads, signing a set request and verifying the
node's signed reply, and the sender's freshness counter.

A key file is one line of 32 hex digits (an AES-128 key), mode 0600. Beside it,
KEYFILE.fresh keeps the sender's state: the request counter's reserve (values below it may
have been sent: a new run starts there, reserving FRESH_BLOCK more before its first send,
so a crash never reuses one) and the last verified reply value (a replayed reply is
refused, across runs too). The state names the key it belongs to (a hash), so a new key
starts from 0 as the node's counters do.

AES-128-CMAC is the `cryptography` package's (pip install landtools[secure])."""
import fcntl
import hashlib
import json
import os
import secrets
import struct
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, Optional

KEY_LEN = 16
FRESH_BLOCK = 64          # request values reserved per state write (as the node's replies)
FV_MAX = 0xFFFFFFFF
BLOB_LEN = 36
BLOB_MAGIC = b"LDSK"
BLOB_VERSION = 1
BLOB_VERSION_OUT = 2      # with the secured outputs' reserves (runtime/node/param_secure.h)
MAX_OUT = 8               # PARAM_SECURE_MAX_OUT
SECURED = ("set_request", "set_reply")


class SecureError(Exception):
    """A key file, key store or state file that cannot be used: the message says why."""


@dataclass(frozen=True)
class Layout:
    auth_id: int
    key_id: int
    fv_bytes: int
    mac_bytes: int
    window: int


def layouts(param_protocol) -> Optional[Dict[str, Layout]]:
    """The secured frames' layouts of spec/frames.yaml's param_protocol.secure; None: sets unsecured."""
    sec = (param_protocol or {}).get("secure")
    if not sec:
        return None
    return {n: Layout(int(sec[n]["auth_id"]), int(sec[n]["key_id"]), int(sec[n]["freshness_bits"]) // 8,
                      int(sec[n]["mac_bits"]) // 8, int(sec[n]["window"])) for n in SECURED}


def _private(path: Path, what: str):
    mode = path.stat().st_mode & 0o777
    if mode & 0o077:
        raise SecureError(f"{path}: mode {mode:03o}: a {what} must be readable by its owner only (chmod 600)")


def generate(path) -> bytes:
    """A new random key into path (which must not exist), mode 0600."""
    path = Path(path)
    key = secrets.token_bytes(KEY_LEN)
    try:
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
    except FileExistsError:
        raise SecureError(f"{path}: exists: not overwritten (a key in use would be lost)") from None
    except OSError as e:
        raise SecureError(f"{path}: {e.strerror}") from None
    with os.fdopen(fd, "w") as f:
        f.write(key.hex() + "\n")
        f.flush()
        os.fsync(f.fileno())
    return key


def read_key(path) -> bytes:
    path = Path(path)
    try:
        _private(path, "key file")
        text = path.read_text().strip()
    except FileNotFoundError:
        raise SecureError(f"{path}: no such key file (landtools key generate FILE)") from None
    except (OSError, UnicodeDecodeError) as e:
        raise SecureError(f"{path}: {getattr(e, 'strerror', None) or e}") from None
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != KEY_LEN or len(text) != 2 * KEY_LEN:
        raise SecureError(f"{path}: not a key file: expected one line of {2 * KEY_LEN} hex digits")
    return key


def encode_slot(key: bytes, key_id: int, rx_last: int = 0, tx_reserved: int = 0, out_reserved=()) -> bytes:
    """The blob param_secure_encode writes: version 1, or version 2 when the node keeps
    reserves for secured outputs (their count and one u32 each before the CRC)."""
    out = list(out_reserved)
    body = (BLOB_MAGIC + struct.pack("<HBB", BLOB_VERSION_OUT if out else BLOB_VERSION, key_id, 1) + key
            + struct.pack("<II", rx_last, tx_reserved))
    if out:
        body += bytes([len(out)]) + b"".join(struct.pack("<I", r) for r in out)
    return body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF)


def out_reserves(blob: bytes):
    """The secured outputs' freshness reserves of a valid version 2 blob ([] for version 1)."""
    if len(blob) <= BLOB_LEN:
        return []
    return [struct.unpack_from("<I", blob, 33 + 4 * i)[0] for i in range(blob[32])]


def decode_slot(blob: bytes):
    """(key, key_id, rx_last, tx_reserved) of a key store blob, None when damaged."""
    version = struct.unpack_from("<H", blob, 4)[0] if len(blob) >= 6 else None
    n = blob[32] if version == BLOB_VERSION_OUT and len(blob) > 32 else 0
    shape = (len(blob) == BLOB_LEN if version == BLOB_VERSION else
             version == BLOB_VERSION_OUT and 1 <= n <= MAX_OUT and len(blob) == BLOB_LEN + 1 + 4 * n)
    if (not shape or blob[:4] != BLOB_MAGIC or blob[7] > 1
            or struct.unpack_from("<I", blob, len(blob) - 4)[0] != zlib.crc32(blob[:-4]) & 0xFFFFFFFF):
        return None
    if blob[7] != 1:
        return b"", blob[6], 0, 0
    rx, tx = struct.unpack_from("<II", blob, 24)
    return blob[8:24], blob[6], rx, tx


def _write_atomic(path: Path, data: bytes, mode: int):
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, mode)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    dfd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(dfd)
    finally:
        os.close(dfd)


def provision(key_file, key_id: int, store) -> str:
    """key_file's key under key_id into a node's key store file, by the rules of landd
    --provision-key (runtime/linux/key_store.h): the same key keeps its counters, another
    key needs another key ID. Returns what was done, in words."""
    if not 0 <= key_id <= 255:
        raise SecureError(f"--key-id: expected 0..255, got {key_id}")
    key, store = read_key(key_file), Path(store)
    rx = tx = 0
    outs = []
    if store.is_symlink() or (store.exists() and not store.is_file()):
        raise SecureError(f"{store}: not a regular file: refused")
    if store.exists():
        _private(store, "key store")
        old = decode_slot(store.read_bytes())
        if old is None:
            raise SecureError(f"{store}: exists but is not a key store (damaged?): not overwritten; remove it first")
        if old[0] == key:
            rx, tx = old[2], old[3]
            outs = out_reserves(store.read_bytes())     # the outputs' counters stay too
        elif old[0] and old[1] == key_id:
            raise SecureError(f"{store}: holds another key under key ID {key_id}: a new key needs a new --key-id "
                            "(rotation, docs/security.md)")
    _write_atomic(store, encode_slot(key, key_id, rx, tx, outs), 0o600)
    return f"key of {key_file} provisioned under key ID {key_id} into {store} (mode 0600)"


def _cmac(key: bytes, msg: bytes) -> bytes:
    try:
        from cryptography.hazmat.primitives import cmac
        from cryptography.hazmat.primitives.ciphers import algorithms
    except ImportError:
        raise SecureError("secured sets need the cryptography package (pip install landtools[secure])") from None
    c = cmac.CMAC(algorithms.AES(key))
    c.update(msg)
    return c.finalize()


def mac(key: bytes, frame_id: int, key_id: int, payload: bytes, fv: int) -> bytes:
    """The full CMAC over what param_secure.h signs: CAN ID (2), key ID, 8 payload bytes, freshness (4)."""
    return _cmac(key, struct.pack("<HB", frame_id, key_id) + bytes(payload).ljust(8, b"\0") + struct.pack("<I", fv))


def auth_frame(key: bytes, lay: Layout, frame_id: int, payload: bytes, fv: int) -> bytes:
    return (bytes([lay.key_id]) + fv.to_bytes(4, "little")[:lay.fv_bytes]
            + mac(key, frame_id, lay.key_id, payload, fv)[:lay.mac_bytes])


def rebuild_fv(last: int, trunc: int, fv_bytes: int, window: int) -> Optional[int]:
    """The full freshness value of a truncated one (SecOC, as the node does); None: cannot be new."""
    span = 1 << (8 * fv_bytes)
    cand = (last & ~(span - 1)) | (trunc & (span - 1))
    if cand <= last:
        cand += span
    return None if cand > FV_MAX or cand - last > window else cand


def verify(key: bytes, lay: Layout, frame_id: int, payload: bytes, auth: bytes, last: int) -> Optional[int]:
    """The freshness value of a correctly signed frame newer than last, else None."""
    if len(auth) != 1 + lay.fv_bytes + lay.mac_bytes or auth[0] != lay.key_id:
        return None
    fv = rebuild_fv(last, int.from_bytes(auth[1:1 + lay.fv_bytes], "little"), lay.fv_bytes, lay.window)
    if fv is None:
        return None
    want = mac(key, frame_id, lay.key_id, payload, fv)[:lay.mac_bytes]
    return fv if secrets.compare_digest(want, bytes(auth[1 + lay.fv_bytes:])) else None


class Sender:
    """A key file and its freshness state (KEYFILE.fresh)."""

    def __init__(self, key_file):
        self.key_file = Path(key_file)
        self.key = read_key(self.key_file)
        self.state_file = self.key_file.with_name(self.key_file.name + ".fresh")
        self._check = hashlib.sha256(self.key).hexdigest()[:16]
        self._next = self._reserved = 0

    def _load(self) -> dict:
        try:
            st = json.loads(self.state_file.read_text())
        except FileNotFoundError:
            return {"key": self._check, "request_reserved": 0, "reply_last": 0}
        except (OSError, ValueError) as e:
            raise SecureError(f"{self.state_file}: unreadable freshness state ({e}): not guessed, as a value "
                            "already sent would be refused; remove it only with a new key") from None
        if st.get("key") != self._check:
            return {"key": self._check, "request_reserved": 0, "reply_last": 0}   # another key: from 0
        return st

    def _update(self, **kw):
        with open(self.key_file, "rb") as lock:      # one sender at a time per key file
            fcntl.flock(lock, fcntl.LOCK_EX)
            st = self._load()
            if "request_reserved" in kw:
                kw["request_reserved"] = max(kw["request_reserved"], st["request_reserved"] + FRESH_BLOCK)
                start = max(st["request_reserved"], 1)
            st.update(kw)
            _write_atomic(self.state_file, json.dumps(st).encode() + b"\n", 0o600)
            return st, (start if "request_reserved" in kw else None)

    def next_request(self) -> int:
        """The next request freshness value, reserved on disk before it is used."""
        if self._next >= self._reserved:
            st, start = self._update(request_reserved=0)
            if start >= FV_MAX:
                raise SecureError(f"{self.key_file}: freshness counter at its end: rotate the key (docs/security.md)")
            self._next, self._reserved = start, min(st["request_reserved"], FV_MAX)
        fv = self._next
        self._next += 1
        return fv

    @property
    def reply_last(self) -> int:
        return int(self._load()["reply_last"])

    def accept_reply(self, fv: int):
        self._update(reply_last=fv)


# ---------------------------------------------------------------------------------------
# A consumer of landd's secured outputs (spec/frames.yaml frames.<name>.secure): what an
# ESC or power module that acts on landd's disarm must do before it believes one.

OUT_CAUSES = ("mac", "freshness", "no_key", "layout")


@dataclass(frozen=True)
class SecuredOutput:
    name: str
    frame_id: int
    dlc: int               # the payload's bytes, without the authentication bytes
    in_frame: bool
    lay: Layout            # lay.auth_id: the following frame's ID (0 for in_frame)


@dataclass
class Verdict:
    frame: str
    accepted: bool
    cause: str = ""        # one of OUT_CAUSES when refused
    fv: Optional[int] = None
    payload: bytes = b""


def secured_outputs(frames_yaml) -> Dict[int, SecuredOutput]:
    """The secured output frames of a parsed spec/frames.yaml, by CAN ID."""
    out = {}
    for name, f in (frames_yaml.get("frames") or {}).items():
        sec = f.get("secure") if f.get("direction") == "out" else None
        if not sec:
            continue
        in_frame = sec["placement"] == "in_frame"
        lay = Layout(0 if in_frame else int(sec["auth_id"]), int(sec["key_id"]), int(sec["freshness_bits"]) // 8,
                     int(sec["mac_bits"]) // 8, int(sec["window"]))
        out[int(f["id"])] = SecuredOutput(name, int(f["id"]), int(f["dlc"]), in_frame, lay)
    return out


class OutputVerifier:
    """Verifies landd's secured outputs as a receiver on the bus sees them, in order: each
    frame's MAC over CAN ID, key ID, payload and the full freshness value (rebuilt from the
    truncated bits as SecOC does), and its freshness ahead of the last accepted one of that
    frame within the window. A frame of placement following is believed only once the
    authentication frame right after it verifies; a secured frame that comes without its
    authentication (a node without a key sends them bare) is refused as `layout`. Refused
    frames never move the freshness. `last` (frame name -> value) is the state a consumer
    must keep across its own restarts, or a replay after it restarts would pass."""

    def __init__(self, key: bytes, frames_yaml, last: Optional[Dict[str, int]] = None):
        if len(key) != KEY_LEN:
            raise SecureError(f"expected a {KEY_LEN}-byte key, got {len(key)}")
        self.key = bytes(key)
        self.outputs = secured_outputs(frames_yaml)
        if not self.outputs:
            raise SecureError("the spec secures no output frame (frames.<name>.secure, docs/security.md)")
        self.by_auth = {o.lay.auth_id: o for o in self.outputs.values() if not o.in_frame}
        self.last: Dict[str, int] = dict(last or {})
        self.pending: Dict[int, bytes] = {}     # following: payload awaiting its authentication frame
        self.counts = {"accepted": 0, **{c: 0 for c in OUT_CAUSES}}

    @classmethod
    def from_spec(cls, key: bytes, spec_dir, last=None):
        import yaml
        with open(Path(spec_dir) / "frames.yaml", encoding="utf-8") as f:
            return cls(key, yaml.safe_load(f), last)

    def _judge(self, o: SecuredOutput, payload: bytes, auth: bytes) -> Verdict:
        lay = o.lay
        v = Verdict(o.name, False, payload=bytes(payload))
        if len(auth) != 1 + lay.fv_bytes + lay.mac_bytes:
            v.cause = "layout"
        elif auth[0] != lay.key_id:
            v.cause = "no_key"
        else:
            last = self.last.get(o.name, 0)
            fv = rebuild_fv(last, int.from_bytes(auth[1:1 + lay.fv_bytes], "little"), lay.fv_bytes, lay.window)
            if fv is None:
                v.cause = "freshness"
            elif not secrets.compare_digest(mac(self.key, o.frame_id, lay.key_id, payload, fv)[:lay.mac_bytes],
                                            bytes(auth[1 + lay.fv_bytes:])):
                v.cause = "mac"
            else:
                self.last[o.name] = fv
                v.accepted, v.fv = True, fv
        self.counts["accepted" if v.accepted else v.cause] += 1
        return v

    def feed(self, can_id: int, data: bytes) -> list:
        """The verdicts one received frame settles (none for a frame that is not a secured
        output's, or a payload still waiting for its authentication frame)."""
        data = bytes(data)
        out = []
        o = self.outputs.get(can_id)
        if o is not None and o.in_frame:
            out.append(self._judge(o, data[:o.dlc], data[o.dlc:]) if len(data) > o.dlc else
                       self._refuse(o, data, "layout"))
        elif o is not None:
            if can_id in self.pending:      # the previous one never got its authentication frame
                out.append(self._refuse(o, self.pending.pop(can_id), "layout"))
            if len(data) != o.dlc:
                out.append(self._refuse(o, data, "layout"))
            else:
                self.pending[can_id] = data
        elif can_id in self.by_auth:
            a = self.by_auth[can_id]
            payload = self.pending.pop(a.frame_id, None)
            out.append(self._refuse(a, b"", "layout") if payload is None else self._judge(a, payload, data))
        return out

    def flush(self) -> list:
        """At the end: every payload still waiting had no authentication frame."""
        out = [self._refuse(self.outputs[i], p, "layout") for i, p in self.pending.items()]
        self.pending.clear()
        return out

    def _refuse(self, o: SecuredOutput, payload: bytes, cause: str) -> Verdict:
        self.counts[cause] += 1
        return Verdict(o.name, False, cause, payload=bytes(payload))
