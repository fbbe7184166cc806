"""The firmware as a node in QEMU, over its SLCAN link (live mode: SysTick time, the flash
store): bad input is counted and dropped without a reset or a stall, a UART overrun drops
the damaged line whole, the watchdog catches a stalled loop (and the boot line says so),
and a parameter set over CAN survives a reset.
"""
import os
import subprocess
import sys
import threading
import time

import pytest

from fwpaths import ELF, ROOT

from landtools.fwqemu import Firmware

sys.path.insert(0, os.path.join(ROOT, "firmware", "host"))


def status_ok(st, boots="1", reset="power-on"):
    assert st["reset"] == reset and st["boots"] == boots, f"the firmware restarted: {st}"


class Reader(threading.Thread):
    """Collects everything the firmware says while a test floods it (so neither side blocks)."""

    def __init__(self, fw):
        super().__init__(daemon=True)
        self.fw, self.tokens, self.stop = fw, [], False

    def run(self):
        while not self.stop:
            try:
                self.tokens.append(self.fw.read_token(0.2))
            except Exception:  # timeout: look at stop again; a closed port ends the thread
                if self.fw.sock is None:
                    return


# Each bad line, and the cause the firmware must count it under (firmware/slcan.h).
BAD = [
    (b"hello", "bad_unknown"), (b"\xff\xfe\x01", "bad_unknown"), (b"Ox", "bad_unknown"), (b"S9", "bad_unknown"),
    (b"t1239", "bad_length"), (b"t12", "bad_length"), (b"t1002AA", "bad_length"), (b"t1001AABB", "bad_length"),
    (b"t10G1AA", "bad_hex"), (b"t1001ZZ", "bad_hex"),
    (b"t8001AA", "bad_id"), (b"T200000001AA", "bad_id"),
    (b"t" + b"1" * 500, "bad_overlong"), (b"@" + b"F" * 300, "bad_overlong"),
]
GOOD = b"t1008" + b"00" * 8  # a local_velocity frame (wrong values or not, the link takes it)


def test_bad_input_counted_and_dropped():
    with Firmware() as fw:
        fw.send(b"O\r")
        assert fw.read_token() == (b"", b"\r")
        for line, cause in BAD:
            fw.send(line + b"\r")
            while True:  # the node's own frames may come in between
                tok, term = fw.read_token()
                if term == b"\a":
                    break
                assert tok[:1] in (b"t", b"!"), f"{line[:20]!r}: unexpected answer {tok!r}"
        want = {}
        for _, cause in BAD:
            want[cause] = want.get(cause, 0) + 1
        st = fw.status()
        for cause, n in want.items():
            assert int(st[cause]) == n, f"{cause}: counted {st[cause]}, sent {n}: {st}"
        assert st["frames"] == "0"

        # A flood: 3000 lines, good and bad, sent as fast as the socket takes them.
        reader = Reader(fw)
        reader.start()
        flood = b"".join((GOOD if i % 3 == 0 else BAD[i % len(BAD)][0]) + b"\r" for i in range(3000))
        t0 = time.monotonic()
        fw.send(flood)
        fw.send(b"!S\r")
        while not any(t.startswith(b"!S ") for t, _ in reader.tokens):
            assert time.monotonic() - t0 < 120, "the firmware stopped answering during the flood"
            time.sleep(0.05)
        reader.stop = True
        reader.join()
        assert not any(t.startswith(b"!BOOT") for t, _ in reader.tokens), "the firmware restarted"
        st = dict(kv.split("=", 1) for t, _ in reader.tokens if t.startswith(b"!S ") for kv in t.decode()[3:].split())
        status_ok(st)
        assert int(st["frames"]) == 1000, st
        bad_total = sum(int(st[c]) for c in set(want))
        assert bad_total == sum(want.values()) + 2000, st
        acks = sum(1 for t, term in reader.tokens if t == b"z" and term == b"\r")
        bels = sum(1 for _, term in reader.tokens if term == b"\a")
        assert (acks, bels) == (1000, 2000), "every line is answered: z for a frame, BEL for a bad line"

        # A good frame still gets through afterwards.
        fw.send(GOOD + b"\r")
        while fw.read_token() != (b"z", b"\r"):
            pass
        st = fw.status()
        assert st["frames"] == "1001"
        status_ok(st)


def test_uart_overrun_drops_the_damaged_line():
    """While the firmware is busy with a replay stream from memory it does not read its ring,
    so a flood on the UART overflows it: the bytes lost are counted, the line they were in
    is dropped whole (bad_lost), and the firmware carries on."""
    from replay import build_stream  # firmware/host/replay.py, build/firmware/replay
    import struct
    import tempfile
    log = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "flight.py"), "log", "--scenario", "normal"],
                         capture_output=True, text=True, check=True).stdout
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "in.log"), "w") as f:
            f.write(log)
        stream, frames, status = build_stream("mc", "", [os.path.join(d, "in.log")], sys.stderr)
        assert status == 0
        path = os.path.join(d, "stream.bin")
        with open(path, "wb") as f:
            f.write(struct.pack("<4sI", b"LDRP", len(stream)) + stream)
        with Firmware(extra=["-device", f"loader,file={path},addr=0x21100000,force-raw=on"]) as fw:
            reader = Reader(fw)
            reader.start()
            fw.send(b"!Sxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx\r" * 400)  # 18 KB of bad lines
            t0 = time.monotonic()
            while not any(t == b"!END" for t, _ in reader.tokens):
                assert time.monotonic() - t0 < 60, "the replay stream did not end"
                time.sleep(0.05)
            time.sleep(1.0)  # the rest of the flood
            reader.stop = True
            reader.join()
            st = fw.status(timeout=60)
    status_ok(st)
    assert int(st["uart_overruns"]) > 0, f"no overrun happened: the test proved nothing: {st}"
    assert int(st["bad_lost"]) >= 1, st
    assert int(st["frames"]) == frames, "the replay stream itself lost nothing"


def test_watchdog_catches_a_stall():
    with Firmware() as fw:
        assert "reset=power-on boots=1" in fw.boot
        fw.send(b"!R\r")
        assert fw.read_token() == (b"", b"\r")
        fw.send(b"!H\r")  # the loop stops kicking
        boot = fw.wait_boot(timeout=30)
        assert "reset=watchdog boots=2" in boot, boot
        status_ok(fw.status(), boots="2", reset="watchdog")


def vehicle_status_disarmed():
    """The first vehicle_status frame of the scripted flight: on the pad, disarmed."""
    import can
    log = subprocess.run([sys.executable, os.path.join(ROOT, "tools", "flight.py"), "log", "--scenario", "normal"],
                         capture_output=True, text=True, check=True).stdout
    line = next(l for l in log.splitlines() if " 105#" in l)
    return can.Message(arbitration_id=0x105, is_extended_id=False, data=bytes.fromhex(line.split("#")[1]))


def test_parameter_set_survives_reset():
    """python-can's slcan interface, as a user's tool would talk to it (landparam's client)."""
    import can
    from landtools.paramclient import Client
    with Firmware() as fw:
        fw.release()
        bus = can.Bus(interface="slcan", channel=fw.url, bitrate=500000)
        try:
            bus.send(vehicle_status_disarmed())  # the node takes sets only from a disarmed vehicle
            c = Client(bus)
            before = c.get("COM_DISARM_LAND").value
            r = c.set("COM_DISARM_LAND", before + 3.0)
            assert r.ok and r.value == before + 3.0, r
        finally:
            bus.shutdown()
        fw.reconnect()
        fw.send(b"!X\r")
        boot = fw.wait_boot()
        assert "reset=reset boots=2" in boot, boot
        while True:
            tok, _ = fw.read_token()
            if tok.startswith(b"!I store"):
                assert tok == b"!I store loaded 1", tok
                break
        fw.release()
        bus = can.Bus(interface="slcan", channel=fw.url, bitrate=500000)
        try:
            assert Client(bus).get("COM_DISARM_LAND").value == before + 3.0
        finally:
            bus.shutdown()
