"""Where the firmware tests find what `make firmware` and `make` built."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("BUILD", os.path.join(ROOT, "build"))
REPLAY = os.path.join(BUILD, "replay")
FW_REPLAY = os.path.join(BUILD, "firmware", "replay")
PREP = os.path.join(BUILD, "firmware", "replay-prep")
ELF = os.path.join(BUILD, "firmware", "landd-fw-test.elf")  # the test hooks (firmware/README.md)
FLIGHT_ELF = os.path.join(BUILD, "firmware", "landd-fw.elf")
# The test image of the worked example's spec, outputs secured (make secout-fw).
SECOUT = os.path.join(BUILD, "secout")
SECOUT_ELF = os.path.join(SECOUT, "build", "firmware", "landd-fw-test.elf")
LOGS = os.environ.get("LOGS", os.path.join(ROOT, "..", "shared", "logs"))

# The test image's key (firmware/main.c seeds it into an empty key slot), and the
# provisioning page, where a programmer writes a key store blob for the firmware to take
# into its key slot at boot (firmware/key_slot.h, firmware/mps2_an386.ld).
TEST_KEY = os.path.join(ROOT, "tests", "fixtures", "secoc-test.key")
KEY_PROVISION_ADDR = 0x21002000
# The key slot's two flash pages (never written by a test: only the firmware writes them).
KEY_SLOT_PAGES = (0x21001000, 0x21001800)


def provision_args(blob_path):
    """QEMU arguments that write a key store blob (what landd --provision-key and landtools
    key provision write) onto the provisioning page, as a programmer would."""
    return ["-device", f"loader,file={blob_path},addr=0x{KEY_PROVISION_ADDR:08X},force-raw=on"]


def fw_key(fw):
    """A copy of the test key (mode 0600, as landtools wants a key file) for one QEMU run:
    its freshness state (KEYFILE.fresh) belongs with that run's key slot, which a new QEMU
    starts empty (resets inside a run keep it, as flash would)."""
    import shutil
    import tempfile
    if getattr(fw, "key_file", None) is None:
        d = tempfile.mkdtemp(prefix="landd-fw-key-")
        fw.key_file = os.path.join(d, "test.key")
        shutil.copy(TEST_KEY, fw.key_file)
        os.chmod(fw.key_file, 0o600)
    return fw.key_file
