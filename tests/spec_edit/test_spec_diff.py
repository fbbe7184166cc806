"""python3 -m generator.spec_diff on the worked example's edit (tests/spec_edit/wow_edit.py) and on no edit."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
import wow_edit  # noqa: E402


def spec_diff(*args):
    r = subprocess.run([sys.executable, "-m", "generator.spec_diff", *args], cwd=ROOT, capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    return r.stdout.splitlines()


def test_no_edit_no_change():
    assert spec_diff("--old", "spec", "--spec", "spec")[1:] == ["no change"]


def test_the_worked_example_in_words(tmp_path):
    wow_edit.apply(ROOT / "spec", tmp_path / "spec")
    out = spec_diff("--old", "spec", "--spec", str(tmp_path / "spec"))
    text = "\n".join(out)
    assert "  + landing_gear: timeout 0.5 s, optional yes, signals wow" in out
    assert any(l.startswith("  + wow: group landing_gear, type bool") for l in out)
    assert any(l.startswith("  + landing_gear: direction in, id 0x106, dlc 1, period 0.1 s") and "field wow 0|1 LE" in l
               for l in out)
    assert "7:wow_or_unknown" in text
    # the element and the state-diagram edge, for the vehicles whose ground contact reads it
    i = out.index("vehicle mc: elements:")
    assert out[i + 1] == "  + wow_or_unknown: kind condition, expr wow, on_lost True"
    assert out[i + 2].startswith("  ~ ground_contact: set disarmed or (") and out[i + 2].endswith(
        "and no_vertical_movement and wow_or_unknown)")
    j = out.index("vehicle mc: state diagram (gen/landd_mc.dot), edge: condition [dwell]")
    assert out[j + 1] == "  ~ in_air -> ground_contact"
    assert "wow_or_unknown" not in out[j + 2] and "wow_or_unknown" in out[j + 3]
    # nothing else: no parameter, no fixed-wing change
    assert "parameters:" not in out and not any(l.startswith("vehicle fw") for l in out)


def test_a_layout_change_is_named(tmp_path):
    wow_edit.apply(ROOT / "spec", tmp_path / "spec")
    p = tmp_path / "spec" / "frames.yaml"
    p.write_text(p.read_text().replace("scale: 0.0001, invalid_raw: 65535}\n      hover_thrust",
                                       "scale: 0.0002, invalid_raw: 65535}\n      hover_thrust", 1))
    out = spec_diff("--old", str(tmp_path / "spec"), "--spec", "spec")
    assert any(l.startswith("  ~ thrust_status: field thrust 0|16 LE scale 0.0002 offset 0 n/a 65535 -> "
                            "0|16 LE scale 0.0001 offset 0 n/a 65535") for l in out), out
    assert "  - landing_gear (removed)" in out


def test_a_git_revision(tmp_path):
    out = spec_diff("HEAD")
    assert out[0].startswith("spec-diff: HEAD -> ")
