"""The sequential path of landtools replay (one log after another) on an archive as PX4's SD
card leaves it: folders walked, rows named by their path below the folder given, two logs of
one file name in different folders both replayed; a run without a matched transition prints
no "nan" offsets."""
import json
import os
import shutil
import subprocess
import sys

import paths  # tests/common
from landtools.px4log import synth


def test_an_sd_card_archive_in_one_run(tmp_path):
    r = subprocess.run(["make", "-s", "-C", str(paths.ROOT), *paths.make_vars(), paths.make_target("replay")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    one = tmp_path / "one.ulg"
    synth.flight(str(one), "1.14")   # no recorded landed transition: nothing to match
    card = tmp_path / "card"
    for rel in ("log/2023-06-14/12_07_42.ulg", "log/2023-06-15/12_07_42.ULG"):
        (card / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(one, card / rel)
    out, js = tmp_path / "o", tmp_path / "r.json"
    r = subprocess.run([sys.executable, "-m", "landtools", "replay", "--no-png", "--replay",
                        str(paths.BUILD / "replay"), "--out", str(out), "--json", str(js), str(card)],
                       capture_output=True, text=True, cwd=str(paths.ROOT), timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    res = json.loads(js.read_text())
    assert set(res) == {"log/2023-06-14/12_07_42", "log/2023-06-15/12_07_42"}, res.keys()
    assert all("offline" in v for v in res.values()), res
    assert "log/2023-06-14/12_07_42" in r.stdout and "log/2023-06-15/12_07_42" in r.stdout
    assert "nan" not in r.stdout.lower(), r.stdout
    assert len({os.path.realpath(p) for p in out.glob("logs/*/inputs.log")}) == 2
