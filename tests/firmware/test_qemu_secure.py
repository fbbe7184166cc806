"""The firmware's key slot and its freshness counters in QEMU (firmware/key_slot.h):

  - a key provisioned as a programmer would (a key store blob, what landd --provision-key
    and landtools key provision write, on the provisioning page) is taken at boot, and
    survives a reset and a power cut in the middle of the key slot's save: after each, the
    owner's sets are taken and a set replayed from before is refused, so the slot kept the
    key and its counters; nothing the link answers contains the key;
  - a test image built from the worked example's spec (land_state and disarm secured,
    make secout-fw) signs its outputs, and landtools.secure.OutputVerifier accepts every
    one across a reset and a power cut during a reserve's save (`!T`): no freshness value
    is used twice.
"""
import os
import time

from fwpaths import ELF, SECOUT, SECOUT_ELF, fw_key, provision_args
from test_qemu_node import PARAM, Slcan, _boot_info, set_request, slcan_frame, vehicle_status_disarmed

from landtools import secure
from landtools.fwqemu import Firmware


def _key_file(tmp_path, name):
    k = tmp_path / name
    secure.generate(k)
    return k


class Link:
    """Everything the firmware says through this test's own reads, kept for a later look."""

    def __init__(self, fw):
        self.fw, self.said = fw, []

    def token(self, timeout):
        tok, term = self.fw.read_token(timeout)
        self.said.append(tok)
        return tok, term

    def ask(self, line, timeout=10.0):
        self.fw.send(line)
        while True:
            tok, term = self.token(timeout)
            if term == b"\a" or not (tok[:1] in (b"t", b"T") or tok.startswith(b"!I")):
                return tok, term

    def open(self):
        """The channel closed, whatever another client left, in step at V's answer, then open."""
        self.fw.send(b"C\rV\r")
        while self.token(10.0)[0] != b"V1013":
            pass
        assert self.ask(b"O\r") == (b"", b"\r")

    def boot(self, timeout=30.0):
        deadline = time.monotonic() + timeout
        while True:
            tok, _ = self.token(deadline - time.monotonic())
            if tok.startswith(b"!BOOT"):
                return tok.decode()


def _signed_set(sender, lay, index, value):
    req = set_request(index, value)
    return req, secure.auth_frame(sender.key, lay, 0x1A0, req, sender.next_request())


def _send_set(link, req, auth, lay):
    status = vehicle_status_disarmed()
    assert link.ask(slcan_frame(status.arbitration_id, bytes(status.data))) == (b"z", b"\r")
    assert link.ask(slcan_frame(0x1A0, req)) == (b"z", b"\r")
    assert link.ask(slcan_frame(lay.auth_id, auth)) == (b"z", b"\r")
    time.sleep(1.5)  # the key slot's save (an erase of 0.6 s) and the reply


def test_a_provisioned_key_survives_a_reset_and_a_power_cut_in_its_save(tmp_path):
    from landtools.paramclient import Client
    kf = _key_file(tmp_path, "owner.key")
    key = secure.read_key(kf)
    blob = tmp_path / "key.store"
    blob.write_bytes(secure.encode_slot(key, 1))
    index = Client(None).resolve(PARAM)
    with Firmware(elf=ELF, extra=provision_args(blob)) as fw:
        info = _boot_info(fw)
        assert "!I key provisioned: key ID 1" in info, info  # the owner's key, not the test key
        fw.key_file = str(kf)
        with Slcan(fw) as c:
            before = c.get(PARAM).value
            assert c.set(PARAM, before + 1.0).ok
            lay = c.layouts["set_request"]
        link = Link(fw)
        sender = secure.Sender(str(kf))
        link.open()
        captured = _signed_set(sender, lay, index, before + 2.0)
        _send_set(link, *captured, lay)
        assert fw.status()["sec_accepted"] == "2"
        # A power cut 100 byte operations into the next save: the key slot's, during its erase.
        assert link.ask(b"!T00000064\r") == (b"", b"\r")
        req, auth = _signed_set(sender, lay, index, before + 3.0)
        status = vehicle_status_disarmed()
        assert link.ask(slcan_frame(status.arbitration_id, bytes(status.data))) == (b"z", b"\r")
        assert link.ask(slcan_frame(0x1A0, req)) == (b"z", b"\r")
        fw.send(slcan_frame(lay.auth_id, auth))   # verified, then its save is cut: no answer
        boot = link.boot()
        assert "boots=2" in boot, boot
        for step in ("cut", "reset"):
            info = _boot_info(fw)
            # QEMU's loader writes the provisioning page again at every reset; the slot already
            # holds that key with counters as high, so nothing is taken.
            assert not any("key provisioned: " in l for l in info), (step, info)
            assert not any("sets refused" in l for l in info), (step, info)
            link.open()
            _send_set(link, *captured, lay)                     # replayed from before the cut
            _send_set(link, *_signed_set(sender, lay, index, before + 4.0), lay)
            st = fw.status()
            assert (st["sec_accepted"], st["sec_freshness"], st["sec_mac"]) == ("1", "1", "0"), (step, st)
            if step == "cut":
                link.ask(b"!X\r")
                assert "boots=3" in link.boot()
        assert link.ask(b"C\r") == (b"", b"\r")
        with Slcan(fw) as c:
            assert c.get(PARAM).value == before + 4.0
        # Nothing the link said holds the key, whatever was asked (the vendor commands
        # without an effect, and the protocol's gets, above).
        link = Link(fw)
        for cmd in (b"!S", b"!K", b"!k", b"!G", b"!D", b"!P", b"V", b"v", b"N", b"F"):
            link.ask(cmd + b"\r")
        text = b"\n".join(link.said).upper()
        assert key.hex().upper().encode() not in text and key not in text


LAND_STATE = 0x180


def _frames(link, n_land_state=0, until_boot=False, timeout=60.0):
    """The SLCAN frames the firmware sends until n_land_state land_state frames came (or up
    to its next boot line); counted, not timed, so that a loaded machine changes nothing."""
    got, deadline = [], time.monotonic() + timeout
    while time.monotonic() < deadline:
        tok, _ = link.token(deadline - time.monotonic())
        if tok[:1] == b"t" and len(tok) >= 5:
            n = int(tok[4:5], 16)
            got.append((int(tok[1:4], 16), bytes.fromhex(tok[5:5 + 2 * n].decode())))
            if not until_boot and sum(1 for fid, _ in got if fid == LAND_STATE) >= n_land_state:
                # its authentication frame is right behind it
                tok, _ = link.token(5.0)
                got.append((int(tok[1:4], 16), bytes.fromhex(tok[5:].decode())))
                return got, None
        elif tok.startswith(b"!BOOT") and until_boot:
            return got, tok.decode()
    raise AssertionError("no reset came" if until_boot else f"fewer than {n_land_state} land_state frames")


def test_secured_outputs_stay_fresh_across_a_reset_and_a_power_cut():
    assert os.path.exists(SECOUT_ELF), f"{SECOUT_ELF} missing (make secout-fw)"
    seen = []
    with Firmware(elf=SECOUT_ELF) as fw:
        key = secure.read_key(fw_key(fw))  # the test image seeds it
        link = Link(fw)
        assert link.ask(b"O\r") == (b"", b"\r")
        got, _ = _frames(link, 6)           # reserves of 4 saved ahead: the reset comes mid-block
        seen += got
        link.fw.send(b"!X\r")
        got, boot = _frames(link, until_boot=True)
        seen += got
        assert "boots=2" in boot, boot
        assert link.ask(b"O\r") == (b"", b"\r")
        got, _ = _frames(link, 3)
        seen += got
        # A power cut 300 byte operations into the next save: a reserve's, during its erase.
        assert link.ask(b"!T0000012C\r") == (b"", b"\r")
        got, boot = _frames(link, until_boot=True)
        seen += got
        assert "boots=3" in boot, boot
        assert link.ask(b"O\r") == (b"", b"\r")
        got, _ = _frames(link, 5)
        seen += got
        st = fw.status()
        assert int(st["sec_out_signed"]) >= 5 and st["sec_out_no_key"] == "0" and st["sec_out_store"] == "0", st
    consumer = secure.OutputVerifier.from_spec(key, os.path.join(SECOUT, "spec"))
    verdicts = [v for fid, data in seen for v in consumer.feed(fid, data)]
    refused = [v for v in verdicts if not v.accepted]
    assert not refused, f"the firmware's own frames refused: {refused[:3]}"
    fvs = [v.fv for v in verdicts if v.frame == "land_state"]
    assert len(fvs) >= 14, fvs
    assert fvs == sorted(set(fvs)), f"a freshness value used twice or going back: {fvs}"
