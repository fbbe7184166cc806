"""What each command's --help promises holds for an installed user too."""
import os
import subprocess
import sys

from landtools import cli
from paths import ROOT


def test_no_help_promises_a_checkout_an_installed_user_has_not():
    """Every command's --help says where its defaults come from for an installed user too."""
    for name in cli.COMMANDS:
        r = subprocess.run([sys.executable, "-m", "landtools", name, "--help"], cwd=ROOT, capture_output=True,
                           text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)), timeout=60)
        text = " ".join(r.stdout.split())
        # (pcap and key read neither spec nor DBC: nothing of a clone to name)
        assert r.returncode == 0 and ("LANDD_ROOT" in text or name in ("pcap", "key")), (name, r.stderr)
        assert "the checkout's" not in text, (name, text[text.index("the checkout's") - 80:][:200])
