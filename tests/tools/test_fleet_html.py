"""The fleet report (--html) in a real browser: Debian's headless Chromium renders the page
(a screenshot that shows the table and a plot) and dumps its DOM (every row there, the sort
working). Chromium is a test prerequisite (scripts/install-deps): missing, this fails."""
import os
import re
import subprocess
import tempfile

import numpy as np
import pytest

import fleet_logs as F

CHROMIUM = "/usr/bin/chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium(*args):
    assert os.access(CHROMIUM, os.X_OK), f"{CHROMIUM} missing: scripts/install-deps installs Debian's chromium"
    with tempfile.TemporaryDirectory() as profile:
        r = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *args], capture_output=True,
                           text=True, timeout=180)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    F.harness()
    d = tmp_path_factory.mktemp("fleet")
    logs = F.archive(str(d / "logs"))
    pf = d / "slow.params"
    pf.write_text("LNDMC_TRIG_TIME=2.5\n")
    page = d / "report.html"
    r = F.replay(["--jobs", "2", "--against", str(pf), "--html", str(page), "--out", str(d / "o"), "--json",
                  str(d / "r.json"), logs])
    assert r.returncode == 0, r.stdout + r.stderr
    return page, F.results(d / "r.json")


def rows_in(dom):
    return re.findall(r'<tr class="[^"]*" data-log="([^"]+)"', dom)


def test_page_is_self_contained_and_lists_every_log(report):
    page, res = report
    text = page.read_text()
    assert "src=\"data:image/png;base64," in text
    assert not re.search(r'src="(?!data:)', text) and "<link" not in text   # nothing fetched from elsewhere
    dom = chromium("--dump-dom", page.as_uri())
    shown = rows_in(dom)
    # every log in its generation's table; the changed ones once more in the table on top
    assert set(shown) == set(res) and sorted(shown) == sorted(list(res) + ["a_114", "b_115"]), shown
    assert shown[:2] == ["a_114", "b_115"]   # a regression run: changed flights first
    assert re.search(r"<h2>PX4 1.14 / mc \(1\)</h2>", dom) and re.search(r"<h2>PX4 1.9 / mc_px4v1_9 \(1\)</h2>", dom)
    assert "error: not a readable ULog" in dom


def _row(name, agree):
    return {"name": name, "meta": {"px4_version": "v1.14.0", "vehicle": "mc"},
            "offline": {"states": {"landed": {"agree": agree, "px4_transitions": [], "our_transitions": [],
                                               "matched": []}}}}


def test_sorting_by_agreement_in_the_browser(tmp_path):
    from landtools.fleet import html
    agrees = {"p": 0.991, "q": 0.9999, "r": 0.95, "s": 0.998}
    page = html.write(str(tmp_path / "p.html"), {n: _row(n, a) for n, a in agrees.items()})
    uri = "file://" + page
    assert rows_in(chromium("--dump-dom", uri)) == ["p", "q", "r", "s"]       # by name as written
    assert rows_in(chromium("--dump-dom", uri + "#sort=agree")) == ["r", "p", "s", "q"]     # worst first
    assert rows_in(chromium("--dump-dom", uri + "#sort=-agree")) == ["q", "s", "p", "r"]    # best first


def test_screenshot_shows_the_table_and_a_plot(report, tmp_path):
    page, _ = report
    shot = tmp_path / "shot.png"
    chromium(f"--screenshot={shot}", "--window-size=1400,1000", page.as_uri())
    import matplotlib.image as mpimg
    img = mpimg.imread(str(shot))
    assert img.shape[0] == 1000 and img.shape[1] == 1400
    rgb = img[..., :3]
    not_white = np.mean(rgb.min(axis=2) < 0.9)
    assert not_white > 0.05, not_white           # not a blank page
    # the plots' colours (matplotlib's blue and orange lines, the state tracks) are there, not
    # only black text on white: some strongly coloured pixels
    sat = rgb.max(axis=2) - rgb.min(axis=2)
    assert np.sum(sat > 0.3) > 500, np.sum(sat > 0.3)
    assert rgb.std() > 0.05
