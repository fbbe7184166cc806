"""The landd firmware (build/firmware/landd-fw-test.elf, the image with the test hooks; the
flight image landd-fw.elf with elf=) in QEMU's mps2-an386, for the firmware's
replay front end (build/firmware/replay: run_stream) and its tests (and for live tests with
python-can's slcan interface).

    with Firmware() as fw:          # QEMU started, boot line seen
        fw.boot                     # "!BOOT landd-fw 0.1.0 reset=power-on boots=1"
        fw.send(b"O\\r"); fw.read_token()
        fw.release()                # frees the serial port for another client...
        can.Bus(interface="slcan", channel=fw.url)   # ...e.g. python-can: socket://127.0.0.1:PORT

UART0 is QEMU's TCP server on a free loopback port; QEMU waits for the first client, so
nothing the firmware prints at boot is lost. `-icount shift=0` (the default here) makes the
guest's time a function of the instructions it ran. QEMU is killed when the block ends.
"""
import os
import shutil
import socket
import struct
import subprocess
import time

from . import candump
from .checkout import find_root

_ROOT = find_root()
ELF = os.path.join(str(_ROOT), "build", "firmware", "landd-fw-test.elf") if _ROOT else "landd-fw-test.elf"
QEMU = "qemu-system-arm"
ICOUNT = "shift=0"


# A replay's SLCAN stream in the board's PSRAM (firmware/replay_source.h, mps2_an386.ld
# __replay_start, __replay_size): header "LDRP" + length, then the bytes.
STREAM_ADDR = 0x21100000
STREAM_MAX = 0x00F00000 - 8


class FirmwareError(RuntimeError):
    pass


def loader_args(path):
    """QEMU's arguments that load a stream file (header included) where the firmware looks.
    build/firmware/replay-prep writes such files."""
    if os.path.getsize(path) > STREAM_MAX + 8:
        raise FirmwareError(f"{path}: more than the firmware's replay area ({STREAM_MAX} bytes)")
    return ["-device", f"loader,file={path},addr=0x{STREAM_ADDR:08X},force-raw=on"]


def stream_loader(path, stream):
    """Writes stream (SLCAN lines) to path behind the header; returns loader_args(path)."""
    with open(path, "wb") as f:
        f.write(struct.pack("<4sI", b"LDRP", len(stream)) + stream)
    return loader_args(path)


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Firmware:
    def __init__(self, elf=ELF, icount=True, boot_timeout=20.0, extra=()):
        self.elf, self.icount, self.boot_timeout = elf, icount, boot_timeout
        self.extra = list(extra)  # more QEMU arguments (the replay's -device loader)
        self.proc = self.sock = None
        self.port = None
        self.boot = None
        self._buf = b""

    @property
    def url(self):
        return f"socket://127.0.0.1:{self.port}"

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc):
        self.stop()

    def command(self):
        cmd = [QEMU, "-M", "mps2-an386", "-display", "none", "-monitor", "none", "-nodefaults",
               "-serial", f"tcp:127.0.0.1:{self.port},server=on,wait=on,nodelay=on", "-kernel", self.elf] + self.extra
        if self.icount is True:
            return cmd + ["-icount", ICOUNT]
        return cmd + (["-icount", self.icount] if self.icount else [])

    def start(self):
        if shutil.which(QEMU) is None:
            raise FirmwareError(f"{QEMU} not found (scripts/install-deps installs it)")
        if not os.path.exists(self.elf):
            raise FirmwareError(f"{self.elf} missing (make firmware)")
        for _ in range(5):  # another program may take the port between the probe and QEMU
            self.port = _free_port()
            self.proc = subprocess.Popen(self.command(), stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                         stderr=subprocess.PIPE)
            if self._connect():
                break
            self.proc.kill()
            self.proc.wait()
        else:
            raise FirmwareError("QEMU did not open its serial port")
        self.boot = self.wait_boot()

    def _connect(self):
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                return False
            try:
                self.sock = socket.create_connection(("127.0.0.1", self.port), timeout=1.0)
                # One short command at a time: Nagle's delay would cost 40 ms a round trip.
                self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                return True
            except OSError:
                time.sleep(0.02)
        return False

    def wait_boot(self, timeout=None):
        """The next boot line (at start, or after a reset); raises if none comes."""
        deadline = time.monotonic() + (timeout or self.boot_timeout)
        while True:
            tok, _ = self.read_token(deadline - time.monotonic())
            if tok.startswith(b"!BOOT"):
                return tok.decode()

    def send(self, data):
        self.sock.sendall(data)

    def read_token(self, timeout=10.0):
        """(text, terminator): the next reply or line, split at CR or BEL (b"\\a")."""
        deadline = time.monotonic() + max(timeout, 0.0)
        while True:
            cut = [i for i in (self._buf.find(b"\r"), self._buf.find(b"\a")) if i >= 0]
            if cut:
                i = min(cut)
                tok, term, self._buf = self._buf[:i], self._buf[i:i + 1], self._buf[i + 1:]
                return tok, term
            left = deadline - time.monotonic()
            if left <= 0:
                raise FirmwareError(f"no reply from the firmware in {timeout:.1f} s (have {self._buf[:80]!r})")
            self.sock.settimeout(left)
            try:
                chunk = self.sock.recv(65536)
            except socket.timeout:
                continue
            if not chunk:
                raise FirmwareError("the firmware's serial port closed (QEMU exited?)")
            self._buf += chunk

    def ask(self, line, timeout=10.0):
        """Sends one command line and returns its answer (text, terminator), passing over the
        node's frames and information lines that come in between. Wait for it before
        release(): QEMU drops what it had not read yet when the client goes."""
        self.send(line)
        while True:
            tok, term = self.read_token(timeout)
            if term == b"\a" or not (tok[:1] in (b"t", b"T", b"r", b"R") or tok.startswith(b"!I")):
                return tok, term

    def status(self, timeout=10.0):
        """The firmware's counters ("!S" reply) as a dict; other lines before it are dropped."""
        self.send(b"!S\r")
        while True:
            tok, term = self.read_token(timeout)
            if tok.startswith(b"!S "):
                return dict(kv.split("=", 1) for kv in tok.decode()[3:].split())

    def reconnect(self):
        """Takes the serial port back after release() (the other client must have closed it)."""
        self.release()
        self._buf = b""
        if not self._connect():
            raise FirmwareError("could not reconnect to the firmware's serial port")
        # End any line the other client left unfinished (python-can's slcan does), so that
        # the next command is a line of its own; its BEL, if any, comes before anything else.
        self.send(b"\r")

    def release(self):
        """Closes this side of the serial port so that another client can connect to url."""
        if self.sock is not None:
            self.sock.close()
            self.sock = None

    def stop(self):
        self.release()
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
        if self.proc is not None:
            self.proc.wait()
            self.proc.stderr.close()
            self.proc = None


def run_stream(stream_path, out=None, iface="vcan0", elf=ELF, timeout=600.0):
    """A replay: the firmware reads the stream file (build/firmware/replay-prep writes them)
    from memory and sends its frames behind the step times ("@"). Writes them to out as
    tools/replay.c does; returns (frames written, refusals, the firmware's final counters)."""
    with Firmware(elf=elf, extra=loader_args(stream_path)) as fw:
        stamp, written, refused, last_error, status = None, 0, [], None, {}
        while True:
            tok, term = fw.read_token(timeout)
            if term == b"\a":
                refused.append(last_error or "refused")
                last_error = None
            elif tok.startswith(b"@"):
                stamp = int(tok[1:], 16)
            elif tok[:1] in (b"t", b"T", b"r", b"R"):
                written += 1
                if out is not None:
                    out.write(candump_line(stamp, iface, tok.decode()) + "\n")
            elif tok.startswith(b"!E "):
                last_error = tok[3:].decode(errors="replace")
            elif tok.startswith(b"!S "):
                status = dict(kv.split("=", 1) for kv in tok.decode()[3:].split())
            elif tok == b"!END":
                return written, refused, status
            elif tok.startswith(b"!BOOT"):
                raise FirmwareError(f"the firmware restarted during the replay: {tok.decode()}")


def candump_line(t, iface, tok):
    """An SLCAN frame line as a candump -l line, as tools/replay.c writes the node's frames."""
    ext = tok[0] in "TR"
    n = 8 if ext else 3
    can_id, dlc = int(tok[1:1 + n], 16), int(tok[1 + n], 16)
    rtr = tok[0] in "rR"
    data = b"" if rtr else bytes.fromhex(tok[2 + n:2 + n + 2 * dlc])
    return candump.format_line(t, iface, can_id, data, extended=ext, rtr=rtr)
