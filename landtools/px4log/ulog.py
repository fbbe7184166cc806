"""Reading a ULog: PX4 version, topics and fields, whatever the release called them."""
import os
import signal
import stat
import threading
from dataclasses import dataclass

import numpy as np

try:
    import pyulog
except ImportError:  # pragma: no cover - reported by the command-line tools
    pyulog = None


@dataclass(frozen=True, order=True)
class Version:
    major: int
    minor: int
    patch: int
    kind: int = 255  # PX4's ver_sw_release type byte: 0 dev, 64 alpha, 128 beta, 192 rc, 255 release

    def __str__(self):
        tag = {0: "-dev", 64: "-alpha", 128: "-beta", 192: "-rc"}.get(self.kind & 0xC0 if self.kind < 255 else 255, "")
        return f"{self.major}.{self.minor}.{self.patch}{tag}"

    def at_least(self, major, minor, patch=0):
        return (self.major, self.minor, self.patch) >= (major, minor, patch)


def parse_release(value):
    """PX4's ver_sw_release: major << 24 | minor << 16 | patch << 8 | type."""
    v = int(value) & 0xFFFFFFFF
    return Version((v >> 24) & 0xFF, (v >> 16) & 0xFF, (v >> 8) & 0xFF, v & 0xFF)


def parse_version_text(text):
    """'v1.14.0', '1.9.0-rc1' -> Version, or None."""
    import re
    m = re.search(r"(\d+)\.(\d+)\.(\d+)", str(text))
    return Version(int(m.group(1)), int(m.group(2)), int(m.group(3))) if m else None


class Topic:
    """One topic instance: numpy arrays by field name, 'timestamp' in microseconds."""

    def __init__(self, name, multi_id, data):
        self.name, self.multi_id, self.data = name, multi_id, data
        self.t = np.asarray(data["timestamp"], dtype=np.int64)
        order = np.argsort(self.t, kind="stable")
        if np.any(order != np.arange(len(order))):
            self.t = self.t[order]
            self.data = {k: np.asarray(v)[order] for k, v in data.items()}

    def __len__(self):
        return len(self.t)

    def has(self, *fields):
        return all(f in self.data for f in fields)

    def field(self, *candidates, default=None):
        """The first of the candidate field names present (PX4 renames fields between releases)."""
        for c in candidates:
            if c in self.data:
                return np.asarray(self.data[c], dtype=np.float64)
        if default is not None:
            return np.full(len(self.t), float(default))
        return None

    def need(self, *candidates):
        """field(), for a field the conversion cannot do without once it reads this topic."""
        v = self.field(*candidates)
        if v is None:
            raise MissingField(f"{self.name}.{candidates[0]}: the log has the topic but not this field")
        return v


class MissingField(ValueError):
    """A topic the converter reads is in the log without a field it needs (not a damaged log:
    a PX4 build that logged the topic differently)."""


class UnreadableLog(ValueError):
    """The file is not a ULog this reader can use (cut, damaged, not a ULog at all)."""


class _ReadTooLong(BaseException):
    """Raised by the alarm: not an Exception, so no handler inside pyulog swallows it."""


# pyulog can loop for ever on some damaged definition sections (it seeks back before a
# message it could not read in full, and reads it again). Reading a real log takes well
# under a second per MB here; a read that takes far longer is a damaged file.
READ_S_BASE = 20.0
READ_S_PER_MB = 2.0


def _deadline(path):
    """Seconds the read of path may take, or None where no alarm can be set (not the main
    thread, or no SIGALRM)."""
    if not hasattr(signal, "setitimer") or threading.current_thread() is not threading.main_thread():
        return None
    try:
        mb = os.path.getsize(path) / 1e6
    except OSError:
        mb = 0.0
    return READ_S_BASE + READ_S_PER_MB * mb


def _on_alarm(signum, frame):
    raise _ReadTooLong()


class Log:
    """A ULog file: info, parameters and topics."""

    def __init__(self, path, ulog=None):
        if ulog is None:
            if pyulog is None:
                raise RuntimeError("pyulog is not installed (pip install pyulog)")
            try:
                st = os.stat(path)
            except OSError as e:
                raise UnreadableLog(f"{path}: {e.strerror}") from None
            if not stat.S_ISREG(st.st_mode):  # a FIFO would block the read; a folder is no log
                raise UnreadableLog(f"{path}: not a regular file")
        limit = _deadline(path) if ulog is None else None
        old = signal.signal(signal.SIGALRM, _on_alarm) if limit is not None else None
        try:
            if limit is not None:
                signal.setitimer(signal.ITIMER_REAL, limit)
            self._read(path, ulog)
        except _ReadTooLong:
            raise UnreadableLog(f"{path}: not a readable ULog (reading it did not end within {limit:.0f} s: "
                                "damaged where the reader cannot get past)") from None
        except MemoryError:
            raise
        except Exception as e:  # pyulog raises whatever a damaged file makes it raise
            why = str(e) or type(e).__name__
            raise UnreadableLog(f"{path}: not a readable ULog ({type(e).__name__}: {why})") from e
        finally:
            if limit is not None:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, old)

    def _read(self, path, ulog):
        ulog = ulog if ulog is not None else pyulog.ULog(path)
        self.path = path
        self.name = os.path.splitext(os.path.basename(path))[0]
        self.u = ulog
        self.info = dict(ulog.msg_info_dict)
        self.start_us = int(ulog.start_timestamp)
        self.last_us = int(ulog.last_timestamp)
        self._topics = {}
        for d in ulog.data_list:
            self._topics[(d.name, d.multi_id)] = Topic(d.name, d.multi_id, d.data)

    # --- identity
    @property
    def version(self):
        if "ver_sw_release" in self.info and int(self.info["ver_sw_release"]) != 0:
            return parse_release(self.info["ver_sw_release"])
        for key in ("ver_sw_tag", "ver_sw"):
            v = parse_version_text(self.info.get(key, ""))
            if v is not None:
                return v
        return None

    def boot_utc(self):
        """When the autopilot booted, as (seconds since the epoch, how it is known), or
        (None, None): from GPS time (time_utc_usec - timestamp), else from PX4's log file
        name (log_N_YYYY-M-D-H-M-S: the logger's clock at the log's start)."""
        for name in ("vehicle_gps_position", "sensor_gps"):
            t = self.topic(name)
            if t is not None and t.has("time_utc_usec"):
                utc = np.asarray(t.data["time_utc_usec"], dtype=np.int64)
                ok = np.nonzero(utc > 0)[0]
                if len(ok):
                    return (utc[ok[0]] - t.t[ok[0]]) / 1e6, "gps"
        import datetime
        import re
        m = re.search(r"(\d{4})-(\d{1,2})-(\d{1,2})-(\d{1,2})-(\d{1,2})-(\d{1,2})", os.path.basename(self.path))
        if m:
            try:
                start = datetime.datetime(*[int(x) for x in m.groups()], tzinfo=datetime.timezone.utc).timestamp()
                return start - self.start_us / 1e6, "file name"
            except ValueError:
                pass
        return None, None

    @property
    def boot_id(self):
        """What identifies the autopilot (for grouping logs of one boot)."""
        return str(self.info.get("sys_uuid", "")) or str(self.info.get("ver_hw", ""))

    # --- topics
    def topic(self, name, multi_id=0):
        t = self._topics.get((name, multi_id))
        return t if (t is not None and len(t) > 0) else None

    def first_topic(self, *names, multi_id=0):
        for n in names:
            t = self.topic(n, multi_id)
            if t is not None:
                return t
        return None

    def topic_names(self):
        return sorted({n for n, _ in self._topics})

    # --- parameters
    @property
    def params(self):
        """Parameters as at the start of the log."""
        return dict(self.u.initial_parameters)

    @property
    def param_changes(self):
        """[(t_us, name, value)] changed during the log."""
        return [(int(t), n, v) for t, n, v in self.u.changed_parameters]


def same_boot(prev, log):
    """Whether log continues prev's boot: same autopilot (sys_uuid) and PX4 build, it starts
    after prev ended (boot time only grows until a reboot), and both boot instants -- from GPS
    time or, failing that, from PX4's log file names -- agree within 30 s. Unknown: no."""
    if not log.boot_id or prev.boot_id != log.boot_id or prev.info.get("ver_sw") != log.info.get("ver_sw"):
        return False
    if log.start_us <= prev.last_us:
        return False
    a, how_a = prev.boot_utc()
    b, how_b = log.boot_utc()
    if a is None or b is None or how_a != how_b:
        return False
    return abs(a - b) < 30.0


def boots(logs):
    """Chains of logs of one boot (same_boot), in boot-time order."""
    chains = []
    for L in sorted(logs, key=lambda x: (x.boot_id, x.info.get("ver_sw", ""), x.start_us)):
        if chains and same_boot(chains[-1][-1], L):
            chains[-1].append(L)
        else:
            chains.append([L])
    return chains
