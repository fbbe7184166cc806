"""landtools/spec.py, the one loader of the spec and DBC facts, and landtools/codec.py on it:
the "not available" raw values and validity flags come from spec/ and the generated DBC
says the same of them; the codec sends and reads NaN as those values; the checkout is
found from any folder inside it and not outside."""
import math
import re

import pytest

from landtools import checkout, spec as landspec
from landtools.codec import Codec

SPEC = landspec.load()
CODEC = Codec(SPEC)


def _dbc_comment_facts():
    """What the generator wrote into the DBC's signal comments (it can say it nowhere else)."""
    inv, valid = {}, {}
    for m in SPEC.db.messages:
        for s in m.signals:
            c = s.comment or ""
            if (x := re.search(r"raw (-?\d+): not available", c)):
                inv[(m.frame_id, s.name)] = int(x.group(1))
            if (x := re.search(r"valid when (\w+)", c)):
                valid[(m.frame_id, s.name)] = x.group(1)
    return inv, valid


def test_not_available_values_and_flags_from_the_spec_match_the_dbc():
    inv, valid = _dbc_comment_facts()
    assert len(inv) >= 10 and len(valid) >= 5          # the comments are there to compare with
    assert SPEC.invalid_raw == inv
    flags = {(SPEC.frame_ids[f], s.name): s.valid_by for f, sigs in SPEC.signals.items()
             for s in sigs.values() if s.valid_by}
    assert flags == valid


def test_raw_ranges_are_the_dbc_limits_within_the_field():
    vx = SPEC.signals["local_velocity"]["vx"]
    assert (vx.scale, vx.raw_lo, vx.raw_hi, vx.invalid_raw) == (0.01, -10000, 10000, -32768)  # +-100 m/s
    armed = SPEC.signals["vehicle_status"]["armed"]
    assert armed.integral and (armed.raw_lo, armed.raw_hi) == (0, 1)


def test_codec_sends_nan_as_not_available_and_reads_it_back_as_nan():
    values = {n: 0.0 for n in CODEC.names["local_velocity"]}
    values.update(vx=1.25, vz=math.nan)
    data = CODEC.encode("local_velocity", values)
    got = CODEC.physical(SPEC.frame_ids["local_velocity"], data)
    assert got["vx"] == pytest.approx(1.25) and math.isnan(got["vz"]) and got["vy"] == 0.0
    raw = SPEC.message("local_velocity").decode(data, scaling=False, decode_choices=False)
    assert raw["vz"] == SPEC.signals["local_velocity"]["vz"].invalid_raw
    with pytest.raises(Exception):       # outside the DBC's range is refused, never clamped silently
        CODEC.encode("local_velocity", dict(values, vz=0.0, vx=150.0))


def test_the_checkout_is_found_from_inside_it_and_not_outside(tmp_path):
    root = checkout.root()
    assert (root / "spec" / "landd.yaml").is_file()
    assert checkout.find_root(root / "docs") == root
    assert checkout.find_root(tmp_path) is None
    with pytest.raises(FileNotFoundError, match="--dbc"):
        landspec.load(tmp_path / "none.dbc", root / "spec")


def test_landd_spec_gen_build_name_another_copy(tmp_path, monkeypatch):
    """LANDD_SPEC/LANDD_GEN/LANDD_BUILD (make test-spec-edit) point the tools at an edited
    copy; --spec and --dbc still win; unset, the checkout's own folders."""
    root = checkout.root()
    for var in ("LANDD_SPEC", "LANDD_GEN", "LANDD_BUILD"):
        monkeypatch.delenv(var, raising=False)
    assert (checkout.spec_dir(), checkout.dbc(), checkout.build("replay")) == \
        (root / "spec", root / "gen" / "landd.dbc", root / "build" / "replay")
    monkeypatch.setenv("LANDD_SPEC", str(tmp_path / "s"))
    monkeypatch.setenv("LANDD_GEN", str(tmp_path / "g"))
    monkeypatch.setenv("LANDD_BUILD", str(tmp_path / "b"))
    assert (checkout.spec_dir(), checkout.dbc(), checkout.build("replay")) == \
        (tmp_path / "s", tmp_path / "g" / "landd.dbc", tmp_path / "b" / "replay")
    assert checkout.spec_dir(tmp_path / "given") == tmp_path / "given"
    assert checkout.dbc(tmp_path / "x.dbc") == tmp_path / "x.dbc"
