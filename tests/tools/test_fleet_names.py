"""The fleet path on archives as they come: PX4's SD card layout (log/<date>/<time>.ulg), names
no one chose for a tool (mathtext, bytes that are not UTF-8, newlines, terminal escapes, the
run's own file names, the longest legal name), folders with glob characters, .ULG, and rows
from an earlier run damaged since."""
import json
import os
import shutil

import pytest

import fleet_logs as F
from landtools.px4log import synth


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    F.harness()
    p = tmp_path_factory.mktemp("flight") / "f.ulg"
    synth.flight(str(p), "1.14")
    return str(p)


def _archive(root, flight, rel_paths):
    """rel_paths: str or bytes paths below root, each a copy of flight."""
    root = os.fsencode(str(root))
    for rel in rel_paths:
        p = os.path.join(root, os.fsencode(rel))
        os.makedirs(os.path.dirname(p), exist_ok=True)
        shutil.copyfile(flight, p)
    return os.fsdecode(root)


def _run(tmp_path, logs, *extra, out="o"):
    out = tmp_path / out
    r = F.replay(["--jobs", "2", "--out", str(out), "--json", str(out / "results.json"), *extra, *logs])
    return r, (F.results(out / "results.json") if (out / "results.json").exists() else None)


def _ok(res, names):
    assert set(res) == set(names), sorted(res)
    for n in names:
        assert "error" not in res[n], (n, res[n])


SD_CARD = ["log/2023-06-14/12_07_42", "log/2023-06-15/12_07_42", "top"]
OTHER_CASE = ["x.ULG", "sub/y.Ulg", "z.uLg"]
MATHTEXT = ["$x^2$", "a$\\frac{$b"]
RAW = [b"bad\xff\xfe", b"new\nline\rcr\ttab", b"esc\x1b[2J\x1b[31m\x07\x7f" + "\u202e".encode()]
OWN = ["against", ".against", "results.json", "logs", "row.json", "..", "a%2Fb", "a/b", "logs/against",
       "row.json/x"]
LONG = ["x" * 251 + ".ulg",            # 255 bytes: NAME_MAX
        "é" * 122 + "%%%%%%.ulg"]      # 254 bytes, longer still once its "%" are written %25


def _stem(f):
    return f[:-4] if f.lower().endswith(".ulg") else f


@pytest.fixture(scope="module")
def zoo(tmp_path_factory, flight):
    """One run over every kind of name, against a params file (the reference replays each log
    too), with --json and --html of long names inside OUT."""
    tmp = tmp_path_factory.mktemp("zoo")
    out = tmp / "o"
    js = out / ("results" * 35 + ".json")   # 250 bytes, in OUT as make replay puts results.json
    files = ([n + ".ulg" for n in SD_CARD + MATHTEXT + OWN] + OTHER_CASE + LONG + [js.name + ".ulg"]
             + [n + b".ulg" for n in RAW])
    logs = _archive(tmp / "a", flight, files)
    params = tmp / "slow.params"
    params.write_text("LNDMC_TRIG_TIME=2.0\n")
    html = out / ("h" * 245 + ".html")
    r = F.replay(["--jobs", "2", "--out", str(out), "--json", str(js), "--html", str(html),
                  "--against", str(params), logs], timeout=900, errors="surrogateescape")   # raw bytes kept to be seen
    names = {_stem(os.fsdecode(f)) for f in files}
    return {"r": r, "res": F.results(js) if js.is_file() else {}, "html": html, "out": out, "names": names,
            "logs": logs, "js": js}


def test_the_run_over_every_kind_of_name_succeeds(zoo):
    assert zoo["r"].returncode == 0, zoo["r"].stdout + zoo["r"].stderr
    _ok(zoo["res"], zoo["names"])
    assert zoo["html"].is_file()


def test_an_sd_card_archive_is_walked_and_rows_named_by_their_path(zoo):
    _ok({n: zoo["res"].get(n, {"error": "no row"}) for n in SD_CARD}, SD_CARD)
    assert "log/2023-06-14/12_07_42" in zoo["r"].stdout


def test_a_log_with_its_extension_in_another_case_gets_its_row(zoo):
    names = [_stem(n) for n in OTHER_CASE]
    _ok({n: zoo["res"].get(n, {"error": "no row"}) for n in names}, names)


def test_mathtext_in_a_name_is_only_text_in_the_plot(zoo):
    _ok({n: zoo["res"].get(n, {"error": "no row"}) for n in MATHTEXT}, MATHTEXT)
    for n in MATHTEXT:
        assert os.path.isfile(zoo["res"][n]["png"])


def test_names_that_are_not_utf8_or_hold_control_characters_are_shown_escaped(zoo):
    r = zoo["r"]
    page = zoo["html"].read_text(encoding="utf-8")
    for text in (r.stdout, r.stderr, page):
        for raw in ("\x1b", "\x07", "\r", "\u202e", "\x7f", "\udcff"):
            assert raw not in text, repr(raw)
    for n in RAW:
        name = os.fsdecode(n)
        assert "error" not in zoo["res"].get(name, {"error": "no row"}), name
        assert os.path.isfile(zoo["res"][name]["png"])
    rows = [ln for ln in r.stdout.splitlines() if ln.endswith(("replayed", "reused"))]
    assert len(rows) == len(zoo["names"])   # one line each: no name broke its row
    for shown in ("bad\\xff\\xfe", "new\\nline", "esc\\x1b[2J\\x1b[31m\\x07\\x7f\\u202e"):
        assert shown in r.stdout and shown in page


def test_a_log_named_like_the_runs_own_files_breaks_nothing(zoo):
    _ok({n: zoo["res"].get(n, {"error": "no row"}) for n in OWN}, OWN)
    reg = json.loads((zoo["out"] / "regression.json").read_text())
    changed = {c["name"] for c in reg["changed"]}
    assert set(OWN) <= changed   # the reference replayed each of them too, and on its own
    for c in reg["changed"]:
        assert os.path.isfile(c["png"])


def test_the_longest_legal_names_are_replayed_and_found_again(zoo):
    names = [_stem(n) for n in LONG]
    _ok({n: zoo["res"].get(n, {"error": "no row"}) for n in names}, names)
    again = F.replay(["--jobs", "2", "--out", str(zoo["out"]), "--json", str(zoo["js"]), zoo["logs"]], timeout=900)
    res = F.results(zoo["js"])
    assert again.returncode == 0, again.stderr
    assert all(res[n]["reused"] for n in zoo["names"]), again.stderr   # distinct folders, found again


def test_a_folder_with_glob_characters_is_a_folder(tmp_path, flight):
    folders = ["logs[1]", "l*gs", "logs?"]
    logs = _archive(tmp_path, flight, [f"{d}/mine{k}.ulg" for k, d in enumerate(folders)]
                    + ["logs1/other.ulg", "logsX/other2.ulg", "lags/other4.ulg"])
    r, res = _run(tmp_path, [os.path.join(logs, d) for d in folders], "--no-png")
    assert r.returncode == 0, r.stderr
    _ok(res, {f"mine{k}" for k in range(len(folders))})


DAMAGED = {"null": "null", "empty_list": "[]", "list": "[1, 2]", "number": "42", "string": '"text"', "empty": "{}"}
DAMAGED_INSIDE = {"offline_null": lambda r: r.update(offline=None), "offline_list": lambda r: r.update(offline=[1]),
                  "agree_text": lambda r: r["offline"]["states"]["landed"].update(agree="high"),
                  "timeline_list": lambda r: r.update(timeline=[["landed"]]),
                  "matched_null": lambda r: r["offline"]["states"]["landed"].update(matched=None),
                  "meta_list": lambda r: r.update(meta=[]),
                  "other_name": lambda r: r.update(name="someone else")}


def test_a_damaged_stored_row_is_replayed_again_and_a_stored_failure_counts_as_failed(tmp_path, flight):
    cases = sorted(DAMAGED) + sorted(DAMAGED_INSIDE)
    logs = _archive(tmp_path / "a", flight, [c + ".ulg" for c in cases])
    with open(os.path.join(logs, "junk.ulg"), "wb") as f:
        f.write(b"not a ULog")
    r, first = _run(tmp_path, [logs], "--no-png")
    assert r.returncode == 0, r.stderr
    for c in cases:
        stored = tmp_path / "o" / "logs" / c / "row.json"
        row = json.loads(stored.read_text())
        if c in DAMAGED:
            stored.write_text(DAMAGED[c])
        else:
            DAMAGED_INSIDE[c](row)
            stored.write_text(json.dumps(row))
    r, res = _run(tmp_path, [logs], "--no-png")
    assert r.returncode == 0, r.stdout + r.stderr
    for c in cases:
        assert "error" not in res[c] and res[c]["reused"] is False, (c, res[c])
        assert res[c]["offline"] == first[c]["offline"], c
    assert res["junk"]["reused"] and "error" in res["junk"]
    summary = [ln for ln in r.stdout.splitlines() if ln.startswith("fleet:")]
    assert len(summary) == 1 and f"{len(cases)} replayed (0 reused from a previous run), 1 failed" in summary[0], \
        summary
