"""The firmware as a node in QEMU, over its SLCAN link (live mode: SysTick time, the flash
store): bad input is counted and dropped without a reset or a stall, a UART overrun drops
the damaged line whole, the watchdog catches a stalled loop (and the boot line says so),
and a parameter set over CAN survives a reset.
"""
import os
import re
import subprocess
import sys
import threading
import time

import pytest

from fwpaths import ELF, FLIGHT_ELF, PREP, fw_key, provision_args

from landtools.fwqemu import Firmware, loader_args



def status_ok(st, boots="1", reset="power-on"):
    assert st["reset"] == reset and st["boots"] == boots, f"the firmware restarted: {st}"


class Reader(threading.Thread):
    """Collects everything the firmware says while a test floods it (so neither side blocks)."""

    def __init__(self, fw):
        super().__init__(daemon=True)
        self.fw, self.tokens, self.stop = fw, [], False
        self.answers = 0  # lines answered: z for a frame, BEL for a bad one

    def run(self):
        while not self.stop:
            try:
                tok, term = self.fw.read_token(0.2)
            except Exception:  # timeout: look at stop again; a closed port ends the thread
                if self.fw.sock is None:
                    return
                continue
            self.tokens.append((tok, term))
            if term == b"\a" or (tok, term) == (b"z", b"\r"):
                self.answers += 1


def uart_rx_ring() -> int:
    """The firmware's UART receive ring, in bytes (firmware/uart_cmsdk.h)."""
    with open(os.path.join(os.path.dirname(__file__), "..", "..", "firmware", "uart_cmsdk.h")) as f:
        m = re.search(r"#define UART_RX_RING (\d+)u", f.read())
    assert m, "UART_RX_RING not found in firmware/uart_cmsdk.h"
    return int(m.group(1))


# Each bad line, and the cause the firmware must count it under (firmware/slcan.h).
BAD = [
    (b"hello", "bad_unknown"), (b"\xff\xfe\x01", "bad_unknown"), (b"Ox", "bad_unknown"), (b"S9", "bad_unknown"),
    (b"t1239", "bad_length"), (b"t12", "bad_length"), (b"t1002AA", "bad_length"), (b"t1001AABB", "bad_length"),
    (b"t10G1AA", "bad_hex"), (b"t1001ZZ", "bad_hex"),
    (b"t8001AA", "bad_id"), (b"T200000001AA", "bad_id"),
    (b"t" + b"1" * 500, "bad_overlong"), (b"@" + b"F" * 300, "bad_overlong"),
]
FLOOD = 1200
GOOD = b"t1008" + b"00" * 8  # a local_velocity frame (wrong values or not, the link takes it)


def test_bad_input_counted_and_dropped():
    with Firmware(elf=ELF) as fw:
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

        # A flood: FLOOD lines, a third good, back to back. The link has no flow control (a
        # real UART has none either): the sender keeps at most half the firmware's receive
        # ring unanswered, as a host must. Flooding past the ring is the overrun test's.
        reader = Reader(fw)
        reader.start()
        n_good = FLOOD // 3
        lines = [(GOOD if i % 3 == 0 else BAD[i % len(BAD)][0]) + b"\r" for i in range(FLOOD)]
        window = uart_rx_ring() // 2
        t0 = time.monotonic()
        ends = [0]  # ends[k]: bytes in the first k lines
        for line in lines:
            while reader.answers < len(ends) - 1 and ends[-1] - ends[reader.answers] + len(line) > window:
                assert time.monotonic() - t0 < 120, f"the firmware stopped answering after {reader.answers} lines"
                time.sleep(0.001)
            fw.send(line)
            ends.append(ends[-1] + len(line))
        fw.send(b"!S\r")
        while not any(t.startswith(b"!S ") for t, _ in reader.tokens):
            assert time.monotonic() - t0 < 120, "the firmware stopped answering during the flood"
            time.sleep(0.05)
        reader.stop = True
        reader.join()
        assert not any(t.startswith(b"!BOOT") for t, _ in reader.tokens), "the firmware restarted"
        st = dict(kv.split("=", 1) for t, _ in reader.tokens if t.startswith(b"!S ") for kv in t.decode()[3:].split())
        status_ok(st)
        assert st["uart_overruns"] == "0", f"the window let the receive ring overflow: {st}"
        assert int(st["frames"]) == n_good, st
        bad_total = sum(int(st[c]) for c in set(want))
        assert bad_total == sum(want.values()) + FLOOD - n_good, st
        acks = sum(1 for t, term in reader.tokens if t == b"z" and term == b"\r")
        bels = sum(1 for _, term in reader.tokens if term == b"\a")
        assert (acks, bels) == (n_good, FLOOD - n_good), "every line is answered: z for a frame, BEL for a bad one"

        # A good frame still gets through afterwards.
        fw.send(GOOD + b"\r")
        while fw.read_token() != (b"z", b"\r"):
            pass
        st = fw.status()
        assert int(st["frames"]) == n_good + 1
        status_ok(st)


def test_uart_overrun_drops_the_damaged_line():
    """While the firmware is busy with a replay stream from memory it does not read its ring,
    so a flood on the UART overflows it: the bytes lost are counted, the line they were in
    is dropped whole (bad_lost), and the firmware carries on."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "in.log"), "w") as f:
            f.write(flight_log("normal"))
        path = os.path.join(d, "stream.bin")
        r = subprocess.run([PREP, "--stream", path, os.path.join(d, "in.log")], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        frames = int(r.stdout.split()[-1])  # "vehicle mc frames N"
        assert frames > 0
        with Firmware(elf=ELF, extra=loader_args(path)) as fw:
            reader = Reader(fw)
            reader.start()
            fw.send(b"!Sxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx\r" * 400)  # 18 KB of bad lines
            t0 = time.monotonic()
            while not any(t == b"!END" for t, _ in reader.tokens):
                assert time.monotonic() - t0 < 60, "the replay stream did not end"
                time.sleep(0.05)
            # The rest of the flood comes in after !END and is answered; wait until it stops.
            seen = -1
            while seen != len(reader.tokens):
                assert time.monotonic() - t0 < 120, "the firmware kept talking after the flood"
                seen = len(reader.tokens)
                time.sleep(1.0)
            reader.stop = True
            reader.join()
            # Whether the flood's last bytes were lost depends on timing. If they were, the
            # firmware drops the next line it gets as damaged (it cannot know whether the
            # lost bytes held a CR): an empty line takes that part, and gets a BEL for it.
            fw.send(b"\r")
            st = fw.status(timeout=60)
            flags = []
            for _ in range(2):  # Lawicel F: bit 3, data overrun, set once, then cleared by the read
                fw.send(b"F\r")
                while not (tok := fw.read_token()[0]).startswith(b"F"):
                    pass
                flags.append(tok)
    assert flags == [b"F08", b"F00"], flags
    status_ok(st)
    assert int(st["uart_overruns"]) > 0, f"no overrun happened: the test proved nothing: {st}"
    assert int(st["bad_lost"]) >= 1, st
    assert int(st["frames"]) == frames, "the replay stream itself lost nothing"


def test_watchdog_catches_a_stall():
    with Firmware(elf=ELF) as fw:
        assert "reset=power-on boots=1" in fw.boot
        fw.send(b"!R\r")
        assert fw.read_token() == (b"", b"\r")
        fw.send(b"!H\r")  # the loop stops kicking
        boot = fw.wait_boot(timeout=30)
        assert "reset=watchdog boots=2" in boot, boot
        status_ok(fw.status(), boots="2", reset="watchdog")


def flight_log(name):
    """A scripted flight's input frames (candump -l text)."""
    return subprocess.run([sys.executable, "-m", "landtools", "flight", "log", "--scenario", name],
                          capture_output=True, text=True, check=True).stdout


def vehicle_status_disarmed():
    """The first vehicle_status frame of the scripted flight: on the pad, disarmed."""
    import can
    line = next(l for l in flight_log("normal").splitlines() if " 105#" in l)
    return can.Message(arbitration_id=0x105, is_extended_id=False, data=bytes.fromhex(line.split("#")[1]))


class Slcan:
    """python-can's slcan interface on the firmware's serial port, as a user's tool talks to
    it, with landparam's client; hands the port back to fw when done."""

    def __init__(self, fw):
        self.fw = fw

    def __enter__(self):
        import can
        from landtools.paramclient import Client
        self.fw.release()
        # No 2 s settling pause (python-can waits for a USB adapter to boot): this one is up.
        self.bus = can.Bus(interface="slcan", channel=self.fw.url, bitrate=500000, sleep_after_open=0)
        self.bus.send(vehicle_status_disarmed())  # the node takes sets only from a disarmed vehicle
        # A set's reply waits for its save, whose erase (0.6 s, flash_emul.h) outlasts the
        # client's default timeout: a retry would send the set twice.
        client = Client(self.bus, reply_timeout=3.0, key_file=fw_key(self.fw))  # sets are secured (docs/security.md)
        bus, plain_set = self.bus, client.set

        def set_disarmed(*args, **kw):
            # The status again before each set: on a loaded machine the one sent at the start
            # can be stale by then, and the node refuses a set without a fresh disarmed status.
            bus.send(vehicle_status_disarmed())
            return plain_set(*args, **kw)
        client.set = set_disarmed
        return client

    def __exit__(self, *exc):
        self.bus.shutdown()
        self.fw.reconnect()


PARAM = "COM_DISARM_LAND"


def test_parameter_set_survives_reset():
    with Firmware(elf=ELF) as fw:
        with Slcan(fw) as c:
            before = c.get(PARAM).value
            r = c.set(PARAM, before + 3.0)
            assert r.ok and r.value == before + 3.0, r
        fw.send(b"!X\r")
        boot = fw.wait_boot()
        assert "reset=reset boots=2" in boot, boot
        while True:
            tok, _ = fw.read_token()
            if tok.startswith(b"!I store"):
                assert tok == b"!I store loaded 1", tok
                break
        with Slcan(fw) as c:
            assert c.get(PARAM).value == before + 3.0


# A secured set saves twice: first the key slot (the request's freshness, before the set is
# judged: docs/security.md), then the store; each erases a 2 KiB page, then programs its blob
# (the key slot's 36 bytes, the store's 32), the header's 12 bytes and the 4-byte magic, each
# rounded up to whole program units (firmware/flash_store.h): 2104 + 2104 byte operations
# with the default 8-byte unit (FW_FLASH_UNIT). An erase takes 0.6 s, beyond the watchdog's
# period: a save that did not serve the watchdog meanwhile would reset the board. The images
# with the other units (landd-fw-test-unit1/16.elf, mk/firmware.mk) are cut at the store's
# magic, where the unit matters.
ERASE_OPS = 2048


def units(n, unit):
    return -(-n // unit) * unit


def key_save_ops(unit):
    return ERASE_OPS + units(36, unit) + units(12, unit) + units(4, unit)


def save_ops(unit):
    return key_save_ops(unit) + ERASE_OPS + units(32, unit) + units(12, unit) + units(4, unit)


def magic_short(unit):
    """The store's magic's last byte not in (its unit's padding is 0xFF already)."""
    return key_save_ops(unit) + ERASE_OPS + units(32, unit) + units(12, unit) + 3


def unit_elf(unit):
    return ELF if unit == 8 else ELF.replace(".elf", f"-unit{unit}.elf")


# In the key slot's erase, in the store's erase and blob, one byte before the store's magic
# is whole, and uncut.
TORN = [(8, ERASE_OPS // 2), (8, key_save_ops(8) + ERASE_OPS // 2), (8, key_save_ops(8) + ERASE_OPS + 16),
        (8, magic_short(8)), (8, save_ops(8))] + \
       [(u, c) for u in (1, 16) for c in (magic_short(u), save_ops(u))]


@pytest.mark.parametrize("unit,cut", TORN)
def test_torn_save_is_ignored_whole(unit, cut):
    """A power cut in the middle of the second save (the firmware resets after `cut` flash
    byte operations): after the restart the first value is in effect, whole; only a save
    that got to its last byte gives the second."""
    from landtools.paramclient import ProtocolError
    total = save_ops(unit)
    with Firmware(elf=unit_elf(unit)) as fw:
        with Slcan(fw) as c:
            first = c.get(PARAM).value + 3.0
            assert c.set(PARAM, first).ok
        assert fw.ask(b"!T%08X\r" % cut) == (b"", b"\r")
        with Slcan(fw) as c:
            try:
                second = c.set(PARAM, first + 2.0)
                assert cut >= total and second.ok, second
            except ProtocolError:  # no reply: the board reset in the middle of the save
                assert cut < total
        st = fw.status()
        if cut < total:
            assert (st["reset"], st["boots"]) == ("reset", "2"), st
        else:
            status_ok(st)
            fw.send(b"!X\r")
            fw.wait_boot()
        with Slcan(fw) as c:
            assert c.get(PARAM).value == (first if cut < total else first + 2.0)


def drain_to_reply(fw, timeout=120.0):
    """Reads the node's frames until the reply of the last command (an empty token)."""
    tok = None
    while tok != b"":
        tok, term = fw.read_token(timeout)
        assert not tok.startswith(b"!BOOT"), f"the firmware restarted: {tok!r}"
    return term


@pytest.mark.realtime
def test_a_clock_far_ahead_does_not_starve_the_watchdog():
    """A replay clock an hour and more ahead means tens of thousands of backup steps: they
    run a few per loop pass, the watchdog served between. Without -icount the guest's time
    is the host's, so a catch-up that took the watchdog period in one go would reset it."""
    with Firmware(elf=ELF, icount=False) as fw:
        for line in (b"!R\r", b"O\r", b"@0000000000000001\r"):
            assert fw.ask(line) == (b"", b"\r")
        for hours in (10, 25):
            fw.send(b"@%016X\r" % (hours * 3600 * 10**6))
            assert drain_to_reply(fw) == b"\r"
        st = fw.status(timeout=60)
    status_ok(st)
    assert int(st["tx"]) > 10000, f"the steps did not run: {st}"


def set_request(index, value, seq=1):
    import struct
    from landtools.paramclient import Client, name_crc
    names = Client(None).names
    return struct.pack("<BBBBf", 3, seq, index, name_crc(names[index]) & 0xFF, value)


def slcan_frame(msg_id, data):
    return b"t%03X%d%s\r" % (msg_id, len(data), data.hex().upper().encode())


def _boot_info(fw):
    """The information lines ("!I ...") right after the boot line."""
    from landtools.fwqemu import FirmwareError
    lines = []
    try:
        while True:
            tok, _ = fw.read_token(2.0)
            if tok.startswith(b"!I"):
                lines.append(tok.decode())
    except FirmwareError:             # nothing more for 2 s: the boot has said all
        return lines


def test_secured_sets_on_the_firmware(tmp_path):
    """The test image holds the test key: a signed set is applied; one signed with another
    key, or replayed, is refused and counted on the status line (sec_*), nothing applied.
    The flight image holds no key until one is written into its key slot: it says so at
    boot and refuses sets (no_key); with the slot written (as a programmer would, here
    QEMU's loader) it takes the owner's signed sets."""
    import can
    from landtools import secure
    from landtools.paramclient import Client, ProtocolError, name_crc
    with Firmware(elf=ELF) as fw:
        assert not any("sets refused" in l for l in _boot_info(fw))
        with Slcan(fw) as c:
            before = c.get(PARAM).value
            assert c.set(PARAM, before + 1.0).ok
            other = tmp_path / "other.key"
            secure.generate(other)
            with pytest.raises(ProtocolError, match="no authenticated reply"):
                Client(c.bus, key_file=other).set(PARAM, before + 2.0)
            # A set under a freshness value the node has accepted already (the sender's first).
            lay = c.layouts["set_request"]
            req = c.req.encode(dict(op=3, seq=9, index=c.resolve(PARAM), check=name_crc(PARAM) & 0xFF,
                                    value=before + 3.0), strict=False)
            auth = secure.auth_frame(c.sender.key, lay, c.req.frame_id, req, 1)
            c.bus.send(can.Message(arbitration_id=c.req.frame_id, is_extended_id=False, data=req))
            c.bus.send(can.Message(arbitration_id=lay.auth_id, is_extended_id=False, data=auth))
            time.sleep(0.5)
            assert c.get(PARAM).value == before + 1.0
        st = fw.status()
        # The other sender's three tries carry its values 1, 2, 3: 1 is stale (refused before any
        # MAC is computed), 2 and 3 fail the MAC; the replay is stale.
        assert (st["sec_accepted"], st["sec_mac"], st["sec_freshness"]) == ("1", "2", "2"), st
    with Firmware(elf=FLIGHT_ELF) as fw:
        assert any("!I sets refused: no key provisioned" in l for l in _boot_info(fw))
        with Slcan(fw) as c:
            assert c.set(PARAM, 3.0).status == "no_key"
        assert fw.status()["sec_no_key"] == "1"
    slot = tmp_path / "key.store"       # what landd --provision-key writes: the same blob
    slot.write_bytes(secure.encode_slot(secure.read_key(fw_key(fw)), 1))
    with Firmware(elf=FLIGHT_ELF, extra=provision_args(slot)) as fw:
        info = _boot_info(fw)
        assert "!I key provisioned: key ID 1" in info and not any("sets refused" in l for l in info), info
        with Slcan(fw) as c:
            assert c.set(PARAM, 3.0).ok


def test_a_listen_only_node_serves_no_parameter_request():
    """Listen-only (L): a set that would be taken when open is neither applied nor saved
    (no reply could go out), and it is counted; open (O), the same request is served."""
    from landtools.paramclient import Client
    index = Client(None).resolve(PARAM)
    status = vehicle_status_disarmed()
    with Firmware(elf=ELF) as fw:
        with Slcan(fw) as c:
            before = c.get(PARAM).value
        fw.send(b"C\rV\r")  # closed, whatever python-can left; in step at V's answer
        while fw.read_token()[0] != b"V1013":
            pass
        assert fw.ask(b"L\r") == (b"", b"\r")
        assert fw.ask(slcan_frame(status.arbitration_id, bytes(status.data))) == (b"z", b"\r")
        # A set as landparam signs it (docs/security.md): the request, then its authentication frame.
        from landtools import secure
        req = set_request(index, before + 3.0)
        lay = c.layouts["set_request"]
        sender = secure.Sender(fw_key(fw))
        auth = secure.auth_frame(sender.key, lay, 0x1A0, req, sender.next_request())
        assert fw.ask(slcan_frame(0x1A0, req)) == (b"z", b"\r")
        assert fw.ask(slcan_frame(lay.auth_id, auth)) == (b"z", b"\r")
        st = fw.status()
        assert st["param_unserved"] == "1" and st["sec_accepted"] == "1", st
        assert fw.ask(b"C\r") == (b"", b"\r")
        fw.send(b"!X\r")
        boot = fw.wait_boot()
        assert "reset=reset boots=2" in boot, boot
        with Slcan(fw) as c:
            assert c.get(PARAM).value == before, "the set made while listening was applied or saved"
            assert c.set(PARAM, before + 3.0).ok
            assert c.get(PARAM).value == before + 3.0


HOOKS = [b"!X", b"!T00000010", b"!H", b"!R", b"!Vmc", b"!B00", b"!A", b"@0000000000000001"]


def test_the_flight_image_refuses_every_test_hook():
    """landd-fw.elf: each test hook answered "!E test hook..." and BEL, counted, nothing
    done (no reset, no hang, no replay mode); the test image says it is one (the other tests
    use its hooks)."""
    with Firmware(elf=FLIGHT_ELF) as fw:
        assert fw.boot.endswith("image=flight"), fw.boot
        # a flight image without a provisioned key says so first (test_secured_sets_on_the_firmware)
        assert any("!I sets refused: no key provisioned" in l for l in _boot_info(fw))
        for hook in HOOKS:
            fw.send(hook + b"\r")
            assert fw.read_token() == (b"!E test hook: not in the flight image", b"\r"), hook
            assert fw.read_token() == (b"", b"\a"), hook
        time.sleep(1.5)  # a hang or a reset would show by now (the watchdog's 1 s)
        st = fw.status()
        status_ok(st)
        assert st["refused"] == str(len(HOOKS)), st
        with Slcan(fw) as c:  # still a node: it serves the parameter protocol
            assert c.get(PARAM).ok
    with Firmware(elf=ELF) as fw:
        assert fw.boot.endswith("image=test"), fw.boot

