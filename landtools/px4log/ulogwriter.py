"""A minimal ULog writer (the subset pyulog and PX4's tools read): header, flag bits, formats,
info, parameters, subscriptions and data. For tests, which make their own small logs.

    w = ULogWriter(start_us=1_000_000)
    w.info("ver_sw_release", 0x010E00FF, "uint32_t")
    w.param("MPC_THR_HOVER", 0.5)
    w.topic("vehicle_local_position", [("uint64_t", "timestamp"), ("float", "vz"), ("bool", "v_z_valid")])
    w.data("vehicle_local_position", {"timestamp": 1_000_000, "vz": 0.1, "v_z_valid": True})
    w.save("x.ulg")
"""
import struct

MAGIC = b"ULog\x01\x12\x35"
_PACK = {"int8_t": "b", "uint8_t": "B", "int16_t": "h", "uint16_t": "H", "int32_t": "i", "uint32_t": "I",
         "int64_t": "q", "uint64_t": "Q", "float": "f", "double": "d", "bool": "?", "char": "c"}


def _msg(kind, payload):
    return struct.pack("<HB", len(payload), ord(kind)) + payload


class ULogWriter:
    def __init__(self, start_us=0):
        self.start_us = int(start_us)
        self._info = []
        self._params = []
        self._topics = {}      # name -> (msg_id, multi_id, [(type, count, field)])
        self._data = []        # (t, seq, bytes)
        self._changed = []

    def info(self, key, value, type_="char[]"):
        if type_ == "char[]":
            v = str(value).encode()
            self._info.append((f"char[{len(v)}] {key}", v))
        else:
            self._info.append((f"{type_} {key}", struct.pack("<" + _PACK[type_], value)))

    def param(self, name, value, t_us=None):
        """An initial parameter (t_us None) or a change during the log."""
        if isinstance(value, int) and not isinstance(value, bool):
            rec = (f"int32_t {name}", struct.pack("<i", value))
        else:
            rec = (f"float {name}", struct.pack("<f", float(value)))
        if t_us is None:
            self._params.append(rec)
        else:
            self._changed.append((int(t_us), rec))

    def topic(self, name, fields, multi_id=0):
        """fields: [(type, name)] or [(type, count, name)] (count > 0: an array)."""
        norm = []
        for f in fields:
            norm.append((f[0], 0, f[1]) if len(f) == 2 else (f[0], int(f[1]), f[2]))
        if norm[0][2] != "timestamp":
            raise ValueError("the first field must be timestamp")
        self._topics[(name, multi_id)] = (len(self._topics), multi_id, norm)

    def data(self, name, values, multi_id=0):
        msg_id, _, fields = self._topics[(name, multi_id)]
        out = bytearray(struct.pack("<H", msg_id))
        for type_, count, fname in fields:
            code = _PACK[type_]
            if count:
                vals = values.get(fname, [0] * count)
                out += struct.pack("<" + code * count, *vals)
            else:
                out += struct.pack("<" + code, values.get(fname, 0))
        self._data.append((int(values["timestamp"]), len(self._data), bytes(out)))

    def to_bytes(self):
        b = bytearray(MAGIC + b"\x01" + struct.pack("<Q", self.start_us))
        b += _msg("B", bytes(8) + bytes(8) + struct.pack("<QQQ", 0, 0, 0))
        written = set()
        for (name, _), (_, _, fields) in sorted(self._topics.items(), key=lambda x: x[1][0]):
            if name in written:
                continue  # one format per message name (instances share it)
            written.add(name)
            fmt = name + ":" + "".join(f"{t}[{c}] {f};" if c else f"{t} {f};" for t, c, f in fields)
            b += _msg("F", fmt.encode())
        for key, val in self._info:
            k = key.encode()
            b += _msg("I", struct.pack("<B", len(k)) + k + val)
        for key, val in self._params:
            k = key.encode()
            b += _msg("P", struct.pack("<B", len(k)) + k + val)
        for (name, multi_id), (msg_id, _, _) in sorted(self._topics.items(), key=lambda x: x[1][0]):
            b += _msg("A", struct.pack("<BH", multi_id, msg_id) + name.encode())
        items = [(t, s, _msg("D", d)) for t, s, d in self._data]
        for t, (key, val) in self._changed:
            k = key.encode()
            items.append((t, 1 << 30, _msg("P", struct.pack("<B", len(k)) + k + val)))
        for _, _, m in sorted(items, key=lambda x: (x[0], x[1])):
            b += m
        return bytes(b)

    def save(self, path):
        with open(path, "wb") as f:
            f.write(self.to_bytes())
        return path
