"""landparam's side of the CAN parameter protocol (spec/frames.yaml param_protocol).

Requests and replies are packed and decoded by cantools from gen/landd_params.dbc; the
parameter names are that DBC's value table of `index` (spec/params.yaml order), and each
request carries the low byte of the CRC-32 of the name, so a node built from another spec
refuses rather than changing the wrong parameter.

Where the spec secures sets (param_protocol.secure, docs/security.md), a set is followed by
its authentication frame, signed with the key file's key (secure.py), and the node's reply
counts only once its own authentication frame verifies: an unsigned or forged reply is
ignored, as if it never came.

After the detector's parameters come the node's own settings (NODE_SETTINGS), kept in
landd's store beside them but not part of the spec: CANNODE_NODE_ID, the DroneCAN node ID
the node starts with (runtime/node/param_blob.h, docs/dronecan.md "The node ID")."""
import itertools
import time
import zlib
from dataclasses import dataclass
from typing import Optional

from . import secure
from .spec import Spec, load

REPLY_TIMEOUT_S = 0.5
# A node stores a set before it answers it: on flash, after an erase (the firmware with
# secured sets erases twice, the key slot's freshness and the store: about 1.2 s in QEMU;
# an STM32F4 sector takes seconds, docs/porting.md "Persistence").
SET_REPLY_TIMEOUT_S = 3.0
RETRIES = 3


@dataclass
class Reply:
    op: str
    index: int
    name: str
    status: str            # "ok" or the refusal
    value: float           # the value in effect

    @property
    def ok(self):
        return self.status == "ok"


class ProtocolError(Exception):
    pass


# The node-level settings, in index order after the spec's parameters; the node owns their
# range check (param_blob_check_node_id), these are for listing and for explaining a refusal.
NODE_SETTINGS = {
    "CANNODE_NODE_ID": {"type": "int", "unit": "", "default": 0, "min": 0, "max": 127,
                        "description": "DroneCAN node ID from the next start (0: classic node, no DroneCAN)"},
}


def name_crc(name: str) -> int:
    return zlib.crc32(name.encode("ascii")) & 0xFFFFFFFF


class Client:
    def __init__(self, bus, spec: Optional[Spec] = None, key_file=None, *, reply_timeout: Optional[float] = None):
        # None: REPLY_TIMEOUT_S for a read, SET_REPLY_TIMEOUT_S for a set; else the one wait for both.
        self.reply_timeout = reply_timeout
        spec = spec or load()
        if spec.params_db is None:
            raise FileNotFoundError(f"{spec.dbc.with_name('landd_params.dbc')}: no parameter protocol DBC (make gen)")
        self.bus = bus
        self.db = spec.params_db
        self.req = self.db.get_message_by_name("param_request")
        self.rep = self.db.get_message_by_name("param_reply")
        index = self.req.get_signal_by_name("index")
        self.names = {int(k): str(v) for k, v in index.choices.items()}
        self.detector = dict(self.names)         # the spec's parameters only (what a QGC file holds)
        for name in NODE_SETTINGS:
            self.names[len(self.names)] = name
        self.index = {v: k for k, v in self.names.items()}
        self.params = dict(spec.params, **NODE_SETTINGS)
        self.rules = spec.rules
        self._seq = itertools.count(1)
        self.layouts = secure.layouts(spec.param_protocol)
        if key_file is not None and self.layouts is None:
            raise secure.SecureError(f"{key_file}: the spec does not secure parameter sets (param_protocol.secure): "
                                   "no key is used; drop --key-file")
        self.sender = secure.Sender(key_file) if key_file is not None else None

    def resolve(self, key: str) -> int:
        if key.isdigit():
            i = int(key)
            if i not in self.names:
                raise KeyError(f"no parameter #{i} (0..{len(self.names) - 1})")
            return i
        if key not in self.index:
            raise KeyError(f"unknown parameter {key!r}")
        return self.index[key]

    def _exchange(self, fields) -> Reply:
        seq = next(self._seq) % 256
        fields = dict(fields, seq=seq)
        import can
        data = self.req.encode(fields, strict=False)
        signed = self.sender is not None and int(fields["op"]) == self._op("set")
        for _ in range(RETRIES):
            self.bus.send(can.Message(arbitration_id=self.req.frame_id, is_extended_id=False, data=data))
            if signed:
                # A fresh value each try: the node refuses one it has seen.
                lay = self.layouts["set_request"]
                auth = secure.auth_frame(self.sender.key, lay, self.req.frame_id, data, self.sender.next_request())
                self.bus.send(can.Message(arbitration_id=lay.auth_id, is_extended_id=False, data=auth))
            wait = self.reply_timeout
            if wait is None:
                wait = SET_REPLY_TIMEOUT_S if int(fields["op"]) == self._op("set") else REPLY_TIMEOUT_S
            end = time.monotonic() + wait
            held = None               # a reply awaiting its authentication frame
            while time.monotonic() < end:
                m = self.bus.recv(timeout=max(0.0, end - time.monotonic()))
                if m is None or m.is_extended_id:
                    continue
                if signed and held is not None and m.arbitration_id == self.layouts["set_reply"].auth_id:
                    r, raw = held
                    held = None
                    lay = self.layouts["set_reply"]
                    fv = secure.verify(self.sender.key, lay, self.rep.frame_id, raw, bytes(m.data),
                                       self.sender.reply_last)
                    if fv is not None:
                        self.sender.accept_reply(fv)
                        return r
                    continue          # forged or replayed: as if it never came
                if m.arbitration_id != self.rep.frame_id:
                    continue
                v = self.rep.decode(bytes(m.data), decode_choices=False)
                if int(v["seq"]) != seq or int(v["op"]) != int(fields["op"]):
                    continue          # a late reply to an earlier request
                status = self.rep.get_signal_by_name("status").choices.get(int(v["status"]), int(v["status"]))
                op = self.rep.get_signal_by_name("op").choices.get(int(v["op"]), int(v["op"]))
                i = int(v["index"])
                r = Reply(str(op), i, self.names.get(i, f"#{i}"), str(status), float(v["value"]))
                if signed and r.status != "no_key":
                    held = (r, bytes(m.data))
                    continue
                return r              # a node without a key cannot sign its no_key: said unauthenticated
        if signed:
            raise ProtocolError(f"no authenticated reply from landd to a signed set after {RETRIES} tries: "
                                "landd drops a set signed with another key or replayed, and its reply counts "
                                "only with a valid signature (is --key-file the node's key? is landd on this bus?)")
        raise ProtocolError(f"no reply from landd to {self.req.name} (op {fields['op']}) "
                            f"after {RETRIES} tries; is landd running on this bus?")

    def _op(self, name):
        return next(int(k) for k, v in self.req.get_signal_by_name("op").choices.items() if str(v) == name)

    def get(self, key: str) -> Reply:
        """By index (digits: the protocol's get) or by name (the protocol's get_by_name)."""
        if key.isdigit():
            i = self.resolve(key)
            return self._exchange(dict(op=self._op("get"), index=i, check=name_crc(self.names[i]) & 0xFF))
        self.resolve(key)             # a typo is reported here, not as the node's unknown_name
        return self._exchange(dict(op=self._op("get_by_name"), index=0, check=0, name_crc=name_crc(key)))

    def check_can_set(self):
        if self.layouts is not None and self.sender is None:
            raise secure.SecureError("the spec secures parameter sets (docs/security.md): give --key-file KEYFILE, "
                                     "the node's key")

    def set(self, key: str, value: float) -> Reply:
        i = self.resolve(key)
        self.check_can_set()
        return self._exchange(dict(op=self._op("set"), index=i, check=name_crc(self.names[i]) & 0xFF,
                                   value=float(value)))

    def explain(self, r: Reply, value: Optional[float] = None) -> str:
        """A refusal in words, with the rule's reason or the parameter's range."""
        p = self.params.get(r.name, {})
        what = f"{r.name}={value:g}" if value is not None else r.name
        why = {
            "out_of_range": f"out of range ({p.get('min', '?'):g} to {p.get('max', '?'):g} {p.get('unit', '')})",
            "not_integer": "takes a whole number" + (" (0 or 1)" if p.get("type") == "bool" else ""),
            "not_finite": "not a finite number",
            "not_disarmed": "the vehicle is armed, or landd has no fresh vehicle_status saying it is disarmed",
            "no_store": "landd runs without --param-store: the value would not survive a restart",
            "store_failed": "landd could not write its parameter store: nothing changed",
            "name_check": "landd was built from another spec (parameter names differ)",
            "no_key": "landd has no key provisioned, or another key ID (landd --provision-key; "
                      "an unauthenticated reply: a node without a key cannot sign)",
        }.get(r.status) or self.rules.get(r.status) or r.status
        if r.status in self.rules:
            why = f"{r.status[5:]}: {why}"
        return f"{what} refused: {why} (in effect: {fmt(r.value)})"


def fmt(v: float) -> str:
    return f"{v:.7g}"          # a float32 has ~7 significant digits
