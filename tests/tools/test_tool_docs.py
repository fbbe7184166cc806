"""docs/landmon.txt is what landmon shows now for the scripted normal flight through the
node (make docs-tools), so the README's screenshot cannot drift from the tool."""
import os
import subprocess
import sys
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


@pytest.mark.slow   # make check's tier leaves it to make test (issue 25 §4)
def test_committed_landmon_text_is_fresh(tmp_path):
    r = subprocess.run(["make", "-s", "-C", ROOT, "build/replay"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    log, node = tmp_path / "normal.log", tmp_path / "landd.log"
    with open(log, "w") as f:
        subprocess.run([sys.executable, "-m", "landtools", "flight", "log", "--scenario", "normal"],
                       cwd=ROOT, stdout=f, stderr=subprocess.DEVNULL, check=True)
    subprocess.run([os.path.join(ROOT, "build", "replay"), "-o", str(node), str(log)], check=True,
                   capture_output=True)
    mk = open(os.path.join(ROOT, "mk", "tools.mk")).read()
    at = mk.split("DOCS_T := ")[1].split()[0]
    out = subprocess.run([sys.executable, "-m", "landtools", "monitor", "--log", str(log), str(node),
                          "--at", at], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert out == open(os.path.join(ROOT, "docs", "landmon.txt")).read(), "run `make docs-tools` and commit"
    assert "disarm in 1.0 s" in out and "landed             yes" in out
    png = os.path.join(ROOT, "docs", "landplot.png")
    assert os.path.getsize(png) < 150_000
