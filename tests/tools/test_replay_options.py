"""build/replay takes --opt=value as build/landd does, and writes its times as candump -l
does ("(%010lu.%06lu)": ten digits of seconds, zero-padded), so that sort and other tools
merge its output with candump's logs."""
import re
import subprocess
import sys

from paths import BUILD, ROOT


def _flight(tmp_path):
    log = tmp_path / "in.log"
    subprocess.run([sys.executable, "-m", "landtools", "flight", "log", "--scenario", "normal", "--start", "12.5",
                    "-o", str(log)], cwd=ROOT, check=True, capture_output=True)
    return log


def test_equals_form_gives_the_same_output(tmp_path):
    log = _flight(tmp_path)
    a, b = tmp_path / "a.log", tmp_path / "b.log"
    subprocess.run([str(BUILD / "replay"), "--vehicle", "mc", "--param", "COM_DISARM_LAND=1.5", "--iface", "can1",
                    "-o", str(a), str(log)], check=True, capture_output=True)
    subprocess.run([str(BUILD / "replay"), "--vehicle=mc", "--param=COM_DISARM_LAND=1.5", "--iface=can1",
                    "-o", str(b), str(log)], check=True, capture_output=True)
    assert a.read_text() == b.read_text() and " can1 181#" in a.read_text()
    r = subprocess.run([str(BUILD / "replay"), "--vehicle=", str(log)], capture_output=True, text=True)
    assert r.returncode != 0


def test_times_are_candumps_ten_dot_six_digits(tmp_path):
    log = _flight(tmp_path)
    out = tmp_path / "out.log"
    subprocess.run([str(BUILD / "replay"), "-o", str(out), str(log)], check=True, capture_output=True)
    lines = out.read_text().splitlines()
    assert lines and all(re.match(r"\(\d{10}\.\d{6}\) \S+ [0-9A-F]{3}#", line) for line in lines), lines[:3]
    # In candump's format, text order is time order: sort merges it with the inputs.
    merged = sorted(log.read_text().splitlines() + lines)
    times = [float(line[1:18]) for line in merged]
    assert times == sorted(times) and lines[0].startswith("(0000000012.")
