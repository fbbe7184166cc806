"""Our detector's states against PX4's own (the log's vehicle_land_detected).

Both are step functions: PX4 publishes vehicle_land_detected on every change and about
once a second, so its last value holds until the next message; ours is the node's
land_state frames (sent on every change and once a second). Per state:
  agree     share of the compared time in which both say the same
  px4/ours  transitions on each side (changes of the state inside the compared time)
  matched   PX4 transitions with one of ours in the same direction within WINDOW_US
            (one to one, closest first); offset = ours - PX4
  missed    PX4 transitions without a match; extra: ours without a match
"""
from dataclasses import dataclass, field

import numpy as np

from ..codec import Codec
from .frames import read_data_frames

STATES = ("landed", "maybe_landed", "ground_contact", "freefall")
WINDOW_US = 500_000


@dataclass
class Track:
    t: np.ndarray   # µs, increasing
    v: np.ndarray   # 0/1

    def at(self, t):
        idx = np.searchsorted(self.t, t, side="right") - 1
        out = np.where(idx >= 0, self.v[np.maximum(idx, 0)], -1)
        return out

    def changes(self, t0, t1):
        """[(t, new value)] for changes inside (t0, t1]."""
        out = []
        for i in range(1, len(self.t)):
            if self.v[i] != self.v[i - 1] and t0 < self.t[i] <= t1:
                out.append((int(self.t[i]), int(self.v[i])))
        return out


def px4_tracks(log):
    ld = log.topic("vehicle_land_detected")
    if ld is None:
        raise ValueError(f"{log.path}: no vehicle_land_detected in the log")
    out = {}
    for s in STATES:
        v = ld.field(s)
        if v is not None:
            out[s] = Track(ld.t.copy(), (v > 0.5).astype(int))
    return out


def our_tracks(frames, codec=None, states=STATES):
    """Tracks from land_state frames ([Frame] in log time)."""
    codec = codec or Codec()
    ls = codec.msg["land_state"]
    t, rows = [], []
    for f in frames:
        if f.id == ls.frame_id and len(f.data) == ls.length:
            d = codec.physical(ls.frame_id, f.data)
            t.append(f.t_us)
            rows.append([int(round(d[s])) for s in states])
    if not t:
        # a harness or node that publishes its land state on DroneCAN (landd.LandState)
        from .dronecan_bridge import land_states
        for tu, d in land_states(frames):
            if all(s in d for s in states):
                t.append(tu)
                rows.append([int(d[s]) for s in states])
    if not t:
        raise ValueError("no land_state frames")
    t = np.array(t, dtype=np.int64)
    rows = np.array(rows)
    return {s: Track(t, rows[:, i]) for i, s in enumerate(states)}


def read_our_tracks(path, codec=None):
    return our_tracks(read_data_frames(path), codec)


def agreement(a, b, t0, t1):
    """Share of [t0, t1] in which the two tracks agree."""
    edges = np.unique(np.concatenate([[t0, t1], a.t[(a.t > t0) & (a.t < t1)], b.t[(b.t > t0) & (b.t < t1)]]))
    starts, ends = edges[:-1], edges[1:]
    same = a.at(starts) == b.at(starts)
    total = float(t1 - t0)
    return float(np.sum((ends - starts)[same]) / total) if total > 0 else float("nan")


def match(px4, ours, window_us=WINDOW_US):
    """One-to-one matching of same-direction transitions, closest pairs first.
    Returns (pairs [(t_px4, t_ours, value)], missed [(t, v)], extra [(t, v)])."""
    cand = []
    for i, (tp, vp) in enumerate(px4):
        for j, (to, vo) in enumerate(ours):
            if vp == vo and abs(to - tp) <= window_us:
                cand.append((abs(to - tp), i, j))
    cand.sort()
    used_p, used_o, pairs = set(), set(), []
    for _, i, j in cand:
        if i in used_p or j in used_o:
            continue
        used_p.add(i)
        used_o.add(j)
        pairs.append((px4[i][0], ours[j][0], px4[i][1]))
    pairs.sort()
    missed = [px4[i] for i in range(len(px4)) if i not in used_p]
    extra = [ours[j] for j in range(len(ours)) if j not in used_o]
    return pairs, missed, extra


@dataclass
class StateResult:
    state: str
    agree: float
    px4: list
    ours: list
    pairs: list
    missed: list
    extra: list

    @property
    def offsets_ms(self):
        return [(to - tp) / 1000.0 for tp, to, _ in self.pairs]


@dataclass
class Result:
    name: str
    t0: int
    t1: int
    states: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def as_dict(self):
        return {
            "name": self.name, "t0_us": self.t0, "t1_us": self.t1, "info": self.info,
            "states": {s: {"agree": r.agree, "px4_transitions": r.px4, "our_transitions": r.ours,
                           "matched": [{"px4_us": a, "ours_us": b, "to": v, "offset_ms": (b - a) / 1000.0}
                                       for a, b, v in r.pairs],
                           "missed": r.missed, "extra": r.extra} for s, r in self.states.items()},
        }


def compare(log, ours, t0=None, t1=None, window_us=WINDOW_US, name=None):
    """ours: {state: Track}. The compared time: from the log's first step (t0; not before
    either side has a value) to its last (t1, default the log's end)."""
    px4 = px4_tracks(log)
    first_px4 = min(tr.t[0] for tr in px4.values())
    first_ours = min(tr.t[0] for tr in ours.values())
    t0 = max(t0 if t0 is not None else log.start_us, first_px4, first_ours)
    t1 = min(t1 if t1 is not None else log.last_us, log.last_us)
    res = Result(name or log.name, int(t0), int(t1))
    for s in STATES:
        if s not in px4 or s not in ours:
            continue
        a, b = px4[s], ours[s]
        pt, ot = a.changes(t0, t1), b.changes(t0, t1)
        pairs, missed, extra = match(pt, ot, window_us)
        res.states[s] = StateResult(s, agreement(a, b, t0, t1), pt, ot, pairs, missed, extra)
    return res


# --- timeline plot -----------------------------------------------------------------------
def plot(log, ours, result, path, title=None, extra_tracks=None):
    """PNG: altitude and thrust above, then each state, PX4 against ours (and optional
    further tracks, e.g. the bus path), disagreements shaded."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    px4 = px4_tracks(log)
    t0, t1 = result.t0, result.t1
    sec = lambda t: (np.asarray(t, dtype=np.float64) - t0) / 1e6  # noqa: E731
    fig, (ax, axs) = plt.subplots(2, 1, figsize=(14, 7), sharex=True, gridspec_kw={"height_ratios": [1.2, 1]})
    lp = log.topic("vehicle_local_position")
    ax.plot(sec(lp.t), -lp.field("z"), color="tab:blue", lw=1, label="altitude -z (m)")
    if lp.has("dist_bottom"):
        db = lp.field("dist_bottom")
        ok = lp.field("dist_bottom_valid", default=0) > 0.5
        if np.any(ok):
            ax.plot(sec(lp.t[ok]), db[ok], ".", ms=1.5, color="tab:cyan", label="dist_bottom (m)")
    ax.set_ylabel("m")
    ax2 = ax.twinx()
    ts = log.topic("vehicle_thrust_setpoint")
    ac = log.topic("actuator_controls_0")
    if ts is not None and ts.has("xyz[2]"):
        ax2.plot(sec(ts.t), -ts.field("xyz[2]"), color="tab:orange", lw=0.7, label="thrust")
    elif ac is not None:
        ax2.plot(sec(ac.t), ac.field("control[3]"), color="tab:orange", lw=0.7, label="thrust (actuator_controls_0[3])")
    ax2.set_ylabel("thrust", color="tab:orange")
    ax2.set_ylim(-0.05, 1.05)
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper right", fontsize=8)
    names = [s for s in STATES if s in result.states]
    extra_tracks = extra_tracks or {}
    rows = []
    for s in names:
        rows.append((f"{s} PX4", px4[s], "black"))
        rows.append((f"{s} landd", ours[s], "tab:green"))
        for label, tracks in extra_tracks.items():
            if s in tracks:
                rows.append((f"{s} {label}", tracks[s], "tab:purple"))
    grid = np.linspace(t0, t1, 4000)
    for i, (label, tr, color) in enumerate(rows):
        y = len(rows) - 1 - i
        tt = np.concatenate([[t0], tr.t[(tr.t > t0) & (tr.t < t1)], [t1]])
        vv = tr.at(tt)
        axs.step(sec(tt), y + 0.7 * np.clip(vv, 0, 1), where="post", color=color, lw=1.2)
    for k, s in enumerate(names):
        bad = px4[s].at(grid) != ours[s].at(grid)
        y_top = len(rows) - 1 - k * (len(rows) // len(names))
        axs.fill_between(sec(grid), y_top - len(rows) // len(names) + 1, y_top + 0.8, where=bad,
                         color="red", alpha=0.25, step="post", lw=0)
    axs.set_yticks([len(rows) - 1 - i + 0.35 for i in range(len(rows))])
    axs.set_yticklabels([r[0] for r in rows], fontsize=8)
    axs.set_xlabel(f"s since {t0 / 1e6:.3f} (log time)")
    summary = "  ".join(f"{s} {100 * result.states[s].agree:.2f}%" for s in names)
    # the log's name as it is: "$...$" in it is no mathtext, and a byte that is not UTF-8
    # or a control character is shown as its escape rather than failing the plot
    from ..display import shown
    fig.suptitle(shown(title or f"{result.name}: {summary}"), fontsize=10, parse_math=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_detail(log, ours, result, path, t_from, t_to, fields=("vehicle_local_position.z_deriv",
                                                             "vehicle_local_position.vz"), hlines=()):
    """A zoom on [t_from, t_to] (s since the compared start): logged samples of the given
    topic.field as points joined by lines (what the log holds; PX4's detector saw many more
    samples in between), horizontal limits, and the states of both detectors below."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0 = result.t0
    a, b = t0 + int(t_from * 1e6), t0 + int(t_to * 1e6)
    sec = lambda t: (np.asarray(t, dtype=np.float64) - t0) / 1e6  # noqa: E731
    fig, (ax, axs) = plt.subplots(2, 1, figsize=(12, 6), sharex=True, gridspec_kw={"height_ratios": [1.5, 1]})
    for spec in fields:
        topic, _, field = spec.partition(".")
        tp = log.topic(topic)
        if tp is None or not tp.has(field):
            continue
        sel = (tp.t >= a) & (tp.t <= b)
        v = tp.field(field)
        if field == "xyz[2]" and topic == "vehicle_thrust_setpoint":
            v = -v
        ax.plot(sec(tp.t[sel]), v[sel], ".-", ms=4, lw=0.8, label=f"{topic}.{field} (logged samples)")
    for y, label in hlines:
        ax.axhline(y, color="red", lw=0.8, ls="--")
        ax.text(t_from, y, f" {label}", color="red", fontsize=8, va="bottom")
    ax.legend(fontsize=8, loc="best")
    px4 = px4_tracks(log)
    rows = []
    for s in STATES:
        if s in result.states:
            rows += [(f"{s} PX4", px4[s], "black"), (f"{s} landd", ours[s], "tab:green")]
    for i, (label, tr, color) in enumerate(rows):
        y = len(rows) - 1 - i
        tt = np.concatenate([[a], tr.t[(tr.t > a) & (tr.t < b)], [b]])
        axs.step(sec(tt), y + 0.7 * np.clip(tr.at(tt), 0, 1), where="post", color=color, lw=1.2)
    axs.set_yticks([len(rows) - 1 - i + 0.35 for i in range(len(rows))])
    axs.set_yticklabels([r[0] for r in rows], fontsize=8)
    axs.set_xlabel(f"s since {t0 / 1e6:.3f} (log time)")
    from ..display import shown
    fig.suptitle(shown(f"{result.name}: {t_from:.2f}..{t_to:.2f} s"), fontsize=10, parse_math=False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
