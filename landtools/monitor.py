"""landmon's model: frames seen on the bus -> what the screen shows. No bus, no clock here:
every frame comes with its time and the view is taken at a given time, so the decoding is
tested with frames the generated C packed (tests/tools/test_landmon.py)."""
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from . import secure
from .spec import Spec, bits, packed

STATUS_COUNTERS = ("rx_frames", "rejected_dlc", "rejected_unknown", "rejected_rtr", "rejected_error",
                   "rejected_range", "rejected_invalid")
HEALTH_COUNTERS = ("uptime", "bus_errors", "time_faults")
COUNTER_MOD = 256            # land_state's rolling counter is 8 bits
# Secured sets as the node judges them (runtime/node/param_secure.c), from what the bus shows.
SECURE_CAUSES = ("mac", "freshness", "no_key", "layout")
PAIR_S = 0.1                 # PARAM_SECURE_PAIR_US: a set's authentication frame follows within 100 ms
FV_HIGH_CANDIDATES = 256     # the first set seen: the bits above the truncated freshness are searched


class SecureWatch:
    """The secured set requests on the bus, judged in the node's order (layout, no key,
    freshness, MAC; param_secure.c) and counted by cause. The node's own counts (its exit
    summary, the firmware's !S line) are not on the bus: node_status has no spare field.
    So these are what a listener can tell, from when it started listening:
      layout     an authentication frame with no set request before it within 100 ms, or of
                 the wrong length; a set request the next one replaced unpaired
      no_key     another key ID than the spec's, or the node's own reply saying no_key (a
                 node with no key provisioned)
      freshness  (key given) a value not ahead of the last accepted one seen, or too far ahead
      mac        (key given) a MAC that does not verify
    The first set seen sets the freshness baseline (its high bits searched by the MAC)."""

    def __init__(self, spec: Spec, key: Optional[bytes]):
        pp = spec.param_protocol
        lays = secure.layouts(pp)
        self.key = key
        self.req_id, self.reply_id = int(pp["request"]), int(pp["reply"])
        self.op_set, self.no_key_status = int(pp["ops"]["set"]), int(pp["status"]["no_key"])
        self.lay = lays["set_request"]
        self.counts = {c: 0 for c in SECURE_CAUSES}
        self.accepted = 0
        self.signed = 0                      # authentication frames seen
        self.last: Optional[int] = None      # last accepted request freshness seen (key given)
        self.held = None                     # (t, payload) of a set request awaiting its frame
        self.answered = None                 # t of a set the node refused for no key

    def feed(self, t: float, can_id: int, data: bytes):
        data = bytes(data)
        if can_id == self.req_id and len(data) == 8 and data[0] == self.op_set:
            if self.held is not None:
                self.counts["layout"] += 1   # the held set never got its frame
            self.held = (t, data)
        elif can_id == self.reply_id and len(data) == 8 and data[0] == self.op_set and data[3] == self.no_key_status:
            self.counts["no_key"] += 1       # a node without a key says so, and drops the set
            self.answered = self.held[0] if self.held is not None else t
            self.held = None
        elif can_id == self.lay.auth_id:
            self.signed += 1
            held, self.held = self.held, None
            answered, self.answered = self.answered, None
            if held is None and answered is not None and 0 <= t - answered <= PAIR_S:
                return                       # the frame of a set the node refused for no key: counted once
            self._judge(t, held, data)

    def _judge(self, t, held, auth):
        lay = self.lay
        if held is None or not 0 <= t - held[0] <= PAIR_S or len(auth) != 1 + lay.fv_bytes + lay.mac_bytes:
            self.counts["layout"] += 1
            return
        if auth[0] != lay.key_id:
            self.counts["no_key"] += 1
            return
        if self.key is None:
            return                           # MAC and freshness cannot be told without the key
        trunc = int.from_bytes(auth[1:1 + lay.fv_bytes], "little")
        tag = auth[1 + lay.fv_bytes:]
        if self.last is None:
            span = 1 << (8 * lay.fv_bytes)
            tries = [h * span + trunc for h in range(min(FV_HIGH_CANDIDATES, (secure.FV_MAX >> (8 * lay.fv_bytes)) + 1))]
        else:
            fv = secure.rebuild_fv(self.last, trunc, lay.fv_bytes, lay.window)
            if fv is None:
                self.counts["freshness"] += 1
                return
            tries = [fv]
        for fv in tries:
            if fv > 0 and secure.mac(self.key, self.req_id, lay.key_id, held[1], fv)[:lay.mac_bytes] == tag:
                self.last = fv
                self.accepted += 1
                return
        self.counts["mac"] += 1


@dataclass
class InputView:
    group: str
    age: Optional[float]       # s since the last frame, None: never seen
    timeout: float
    frames: int

    @property
    def status(self):
        if self.age is None:
            return "never"
        return "fresh" if self.age < self.timeout else "LOST"


@dataclass
class View:
    now: float
    node_seen: bool
    states: Dict[str, bool] = field(default_factory=dict)
    since: Dict[str, Optional[float]] = field(default_factory=dict)   # s in the current value, None: unknown
    conditions: Dict[str, bool] = field(default_factory=dict)
    lost_groups: List[str] = field(default_factory=list)
    # required groups the node has not received since it started: its auto-disarm waits for
    # them (land_state.disarm_waits); None: no land_state, or one without those bits
    disarm_waits: Optional[List[str]] = None
    armed: Optional[bool] = None
    disarm_after: float = 0.0
    disarm_from_node: bool = False          # COM_DISARM_LAND read from the node, not the spec default
    disarm_in: Optional[float] = None       # s until the node's auto-disarm, if armed and landed
    disarms_seen: int = 0
    last_disarm_t: Optional[float] = None
    status: Dict[str, int] = field(default_factory=dict)
    health: Dict[str, int] = field(default_factory=dict)
    e2e: Dict[str, int] = field(default_factory=dict)   # node_e2e, if the node has sent one
    inputs: List[InputView] = field(default_factory=list)
    land_state_frames: int = 0
    land_state_missed: int = 0              # gaps in the rolling counter
    node_age: Optional[float] = None        # s since the last land_state
    listening: Optional[float] = None       # s since the first land_state (a state unchanged since: held longer)
    # secured sets seen on the bus (SecureWatch); None: the spec does not secure sets
    secure: Optional[dict] = None
    dronecan: List["DcView"] = field(default_factory=list)   # one per (message or service type, source node)
    dronecan_frames: int = 0
    dronecan_rejected: Dict[str, int] = field(default_factory=dict)


@dataclass
class DcView:
    """The last DroneCAN transfer of one type from one node, decoded (landtools.dronecan_rx)."""
    lines: List[str]           # the transfer's title, then its fields with the signals they feed
    transfers: int
    age: float                 # s since its last frame
    priority: int


class Monitor:
    def __init__(self, spec: Spec, disarm_after: Optional[float] = None, key: Optional[bytes] = None):
        """key: the secured sets' key (landtools key generate), to judge MAC and freshness too."""
        self.spec = spec
        self.secure = SecureWatch(spec, key) if secure.layouts(spec.param_protocol) else None
        self.disarm_after = float(spec.params["COM_DISARM_LAND"]["default"] if disarm_after is None else disarm_after)
        self.msg = {n: spec.message(n) for n in ("land_state", "disarm", "node_status", "node_health",
                                                 "node_e2e", "vehicle_status")}
        self.ids = {m.frame_id: n for n, m in self.msg.items()}
        self.disarm_from_node = False
        if spec.params_db is not None:        # parameter replies (anyone's) tell the node's COM_DISARM_LAND
            self.msg["param_reply"] = spec.params_db.get_message_by_name("param_reply")
            self.ids[self.msg["param_reply"].frame_id] = "param_reply"
        self.states: Dict[str, bool] = {}
        self.changed_at: Dict[str, Optional[float]] = {}
        self.conditions = 0
        self.lost_groups = 0
        self.disarm_waits: Optional[int] = None
        self.armed: Optional[bool] = None
        self.status: Dict[str, int] = {}
        self.health: Dict[str, int] = {}
        self.e2e: Dict[str, int] = {}
        self.input_last: Dict[str, float] = {}
        self.input_count: Dict[str, int] = {g: 0 for g in spec.groups}
        self.land_state_frames = 0
        self.missed = 0
        self.last_counter: Optional[int] = None
        self.last_land_state: Optional[float] = None
        self.first_land_state: Optional[float] = None
        self.disarms = 0
        self.last_disarm: Optional[float] = None
        # 29-bit frames that are not the spec's own are DroneCAN, as the node takes them
        self.extended_ids = {f["id"] for f in spec.frames.values() if f.get("extended")}
        self.dc = None                     # the DroneCAN decoder, made at the first such frame
        self.dc_frames = 0
        self.dc_last: Dict[tuple, tuple] = {}     # (service, type, source) -> (transfer, count)
        self.last_frame = None             # the last DroneCAN frame's FrameInfo (landmon --frames)

    def feed(self, t: float, can_id: int, data: bytes, extended: bool = False) -> Optional[str]:
        """Takes one frame received at t (s); returns what it was (frame name; a DroneCAN
        frame: the type of the transfer it completed, else "dronecan") or None."""
        if extended and can_id not in self.extended_ids:
            return self._dronecan(t, can_id, data)
        if self.secure is not None:
            self.secure.feed(t, can_id, data)
        group = self.spec.inputs.get(can_id)
        if group is not None:
            self.input_last[group] = t
            self.input_count[group] += 1
        name = self.ids.get(can_id)
        if name is None:
            return group
        try:
            v = self.msg[name].decode(bytes(data), decode_choices=False)
        except Exception:            # a frame of another layout on this ID: not ours to show
            return None
        if name == "land_state":
            self._land_state(t, v)
        elif name == "disarm":
            self.disarms += 1
            self.last_disarm = t
        elif name == "node_status":
            self.status = {k: int(v[k]) for k in STATUS_COUNTERS if k in v}
        elif name == "node_health":
            self.health = {k: int(v[k]) for k in HEALTH_COUNTERS if k in v}
            self.lost_groups = packed(v, self.spec.masks).get("lost_groups", self.lost_groups)
        elif name == "node_e2e":
            self.e2e = {k: int(n) for k, n in v.items()}   # every signal of node_e2e is a counter
        elif name == "vehicle_status":
            self.armed = bool(v["armed"])
        elif name == "param_reply":
            index = self.msg[name].get_signal_by_name("index").choices.get(int(v["index"]))
            if str(index) == "COM_DISARM_LAND" and int(v["status"]) == 0:
                self.disarm_after, self.disarm_from_node = float(v["value"]), True
        return name

    def _dronecan(self, t, can_id, data):
        from . import dronecan_rx
        if self.dc is None:
            self.dc = dronecan_rx.Decoder(self.spec.spec_dir, self.spec.states, self.spec.conditions,
                                          self.spec.groups)
        self.dc_frames += 1
        info = self.last_frame = self.dc.feed(t, can_id, data)
        tr = info.transfer
        if tr is None:
            return "dronecan"
        _, count = self.dc_last.get(tr.key, (None, 0))
        self.dc_last[tr.key] = (tr, count + 1)
        for name, _b in self.dc.inputs.get(tr.type_name, []):
            if name in tr.bound:               # a bound message fills its group, as a classic frame does
                group = _b.get("group")
                if group in self.input_count:
                    self.input_last[group] = t
                    self.input_count[group] += 1
        return tr.type_name or "dronecan"

    def _land_state(self, t, v):
        first = self.land_state_frames == 0
        for s in self.spec.states:
            now = bool(v[s])
            if first:
                self.changed_at[s] = None        # how long it has held before we listened: unknown
            elif now != self.states.get(s):
                self.changed_at[s] = t
            self.states[s] = now
        masks = packed(v, self.spec.masks)
        self.conditions = masks["conditions"]
        self.lost_groups = masks["lost_groups"]
        self.disarm_waits = masks.get("disarm_waits")     # a DBC from before the field: not shown
        c = int(v["counter"])
        if self.last_counter is not None:
            self.missed += (c - self.last_counter - 1) % COUNTER_MOD
        self.last_counter = c
        self.land_state_frames += 1
        self.last_land_state = t
        if self.first_land_state is None:
            self.first_land_state = t

    def view(self, now: float) -> View:
        v = View(now=now, node_seen=self.land_state_frames > 0, disarm_after=self.disarm_after,
                 disarm_from_node=self.disarm_from_node)
        v.states = dict(self.states)
        v.since = {s: (None if t is None else now - t) for s, t in self.changed_at.items()}
        v.conditions = {c: bool(self.conditions >> i & 1) for i, c in enumerate(self.spec.conditions)}
        v.lost_groups = bits(self.lost_groups, self.spec.groups)
        if self.disarm_waits is not None:
            v.disarm_waits = bits(self.disarm_waits, self.spec.groups)
        v.armed = self.armed
        if self.armed and self.states.get("landed") and self.disarm_after > 0:
            held = v.since.get("landed")
            if held is not None:
                v.disarm_in = max(0.0, self.disarm_after - held)
        v.disarms_seen, v.last_disarm_t = self.disarms, self.last_disarm
        v.status, v.health, v.e2e = dict(self.status), dict(self.health), dict(self.e2e)
        v.inputs = [InputView(g, (now - self.input_last[g]) if g in self.input_last else None,
                              self.spec.group_timeout[g], self.input_count[g]) for g in self.spec.groups]
        v.land_state_frames, v.land_state_missed = self.land_state_frames, self.missed
        v.node_age = None if self.last_land_state is None else now - self.last_land_state
        v.listening = None if self.first_land_state is None else now - self.first_land_state
        if self.secure is not None:
            w = self.secure
            v.secure = dict(w.counts, accepted=w.accepted, signed=w.signed, keyed=w.key is not None)
        if self.dc is not None:
            from .dronecan_rx import transfer_lines
            v.dronecan = [DcView(transfer_lines(tr), n, now - tr.t, tr.id.priority)
                          for _, (tr, n) in sorted(self.dc_last.items())]
            v.dronecan_frames = self.dc_frames
            v.dronecan_rejected = {k: n for k, n in self.dc.rejected.items() if n}
        return v


def _dur(s: Optional[float]) -> str:
    return "?" if s is None else f"{s:.1f} s"


def render(v: View, title: str = "landmon") -> str:
    """The screen, as plain text (the same in a terminal, in --once output and in docs/)."""
    out = [f"{title}  t={v.now:.1f} s"]
    if not v.node_seen:
        out.append("  no land_state frame from landd yet")
    else:
        active = [s for s, on in v.states.items() if on]
        out.append(f"  node: land_state {v.land_state_frames} frames, {v.land_state_missed} missed, "
                   f"last {_dur(v.node_age)} ago")
        out.append("")
        out.append("  STATE              VALUE  FOR")
        for s, on in v.states.items():
            held = v.since.get(s)
            out.append(f"  {s:18} {'yes' if on else 'no ':5}  "
                       f"{_dur(held) if held is not None else '> ' + _dur(v.listening)}")
        out.append(f"  => {', '.join(active) if active else 'in air'}")
        out.append("")
        held = [c for c, on in v.conditions.items() if on]
        out.append(f"  conditions holding: {' '.join(held) if held else '-'}")
        out.append(f"  conditions not:     {' '.join(c for c, on in v.conditions.items() if not on) or '-'}")
    out.append("")
    arm = "unknown (no vehicle_status)" if v.armed is None else ("ARMED" if v.armed else "disarmed")
    line = (f"  vehicle: {arm}; auto-disarm after {v.disarm_after:g} s landed "
            f"({'the node says' if v.disarm_from_node else 'spec default'})")
    if v.disarm_after <= 0:
        line += " (off)"
    elif v.disarm_in is not None:
        line += f"; disarm in {v.disarm_in:.1f} s"
    out.append(line)
    if v.disarm_waits:
        out.append(f"  auto-disarm waits for: {' '.join(v.disarm_waits)} (required, never received since "
                   "the node started: no disarm until they come)")
    elif v.disarm_waits is not None:
        out.append("  auto-disarm waits for: - (every required input group received)")
    if v.disarms_seen:
        out.append(f"  disarm frames seen: {v.disarms_seen} (last at t={v.last_disarm_t:.1f} s)")
    out.append("")
    out.append("  INPUT            STATUS  AGE       TIMEOUT  FRAMES")
    for i in v.inputs:
        age = "-" if i.age is None else f"{i.age * 1000:.0f} ms"
        out.append(f"  {i.group:16} {i.status:7} {age:9} {f'{i.timeout:g} s':8} {i.frames}")
    out.append(f"  lost (as landd sees them): {' '.join(v.lost_groups) if v.lost_groups else '-'}")
    if v.status or v.health:
        out.append("")
        out.append("  node_status: " + (" ".join(f"{k}={n}" for k, n in v.status.items()) or "-"))
        out.append("  node_health: " + (" ".join(f"{k}={n}" for k, n in v.health.items()) or "-"))
    if any(v.e2e.values()):         # all zero: no frame is protected, nothing to show
        out.append("  node_e2e:    " + " ".join(f"{k}={n}" for k, n in v.e2e.items()))
    sec = v.secure
    if sec is not None and (sec["signed"] or any(sec[c] for c in SECURE_CAUSES)):
        refused = ", ".join(f"{sec[c]} {c.replace('_', '-')}" for c in SECURE_CAUSES)
        if sec["keyed"]:
            out.append(f"  secured sets (seen on the bus, checked with the key): {sec['accepted']} accepted; "
                       f"refused: {refused}")
        else:
            out.append(f"  secured sets (seen on the bus; no --key-file, MAC and freshness not checked): "
                       f"{sec['signed']} signed; refused: {refused}")
    if v.dronecan_frames:
        out.append("")
        out.append(f"  DRONECAN: {v.dronecan_frames} frames, {sum(d.transfers for d in v.dronecan)} transfers; "
                   f"rejected: {' '.join(f'{k}={n}' for k, n in v.dronecan_rejected.items()) or '-'}")
        for d in v.dronecan:
            out.append(f"  {d.lines[0]}; prio {d.priority}, {d.transfers} transfers, last {d.age * 1000:.0f} ms ago")
            out.extend(f"    {ln.strip()}" for ln in d.lines[1:])
    return "\n".join(out) + "\n"
