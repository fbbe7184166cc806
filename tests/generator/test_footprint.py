"""What the generated tables do to save flash (bench figure 2): names can be left out, and
no function body is emitted twice."""
import glob
import os
import re
import subprocess

import pytest

from conftest import ROOT

CC = os.environ.get("CC", "gcc")
NAMES = ("LNDMC_Z_VEL_MAX", "m/s", "thr_min_below_hover", "local_velocity", "ground_contact", "hte_recent",
         "no_vertical_movement")


def _strings_of(tmp_path, src, *defs):
    obj = tmp_path / (os.path.basename(src) + "".join(defs).replace("-D", "_") + ".o")
    subprocess.run([CC, "-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", *defs,
                    "-Iruntime/core", "-Igen", "-c", src, "-o", str(obj)], cwd=ROOT, check=True)
    # The constant data only (function names in the symbol table do not count), section by section.
    heads = subprocess.run(["objdump", "-h", str(obj)], check=True, capture_output=True, text=True).stdout
    data = b""
    for k, sec in enumerate(sorted(set(re.findall(r"\s(\.rodata\S*)", heads)))):
        part = tmp_path / f"{obj.name}.{k}"
        subprocess.run(["objcopy", f"--dump-section={sec}={part}", str(obj), str(tmp_path / "scratch.o")], check=True)
        data += part.read_bytes() + b"\0"
    return data


@pytest.mark.parametrize("src", ["gen/landd_spec.c", "gen/landd_vehicle_mc.c"])
def test_no_names_build_leaves_every_name_out(tmp_path, src):
    with_names = _strings_of(tmp_path, src)
    without = _strings_of(tmp_path, src, "-DLANDD_NO_NAMES")
    present = [n for n in NAMES if n.encode() + b"\0" in with_names]
    assert present, "the default build should carry the names"
    assert not [n for n in present if n.encode() + b"\0" in without]


def _functions(text):
    """(return type, body) of every function a vehicle file defines for its tables: the dwell
    functions and the segments."""
    return re.findall(r"^static (bool|float) \w+\((?:const )?landd_t \*d, [^)]*\)\n\{\n"
                      r"((?:    .*\n)*?)\}$", text, re.M)


@pytest.mark.parametrize("path", sorted(glob.glob(os.path.join(ROOT, "gen", "landd_vehicle_*.c"))))
def test_no_function_body_is_emitted_twice(path):
    text = open(path, encoding="utf-8").read()
    fns = _functions(text)
    segments = re.findall(r"^static bool (segment_\d+)\(", text, re.M)
    assert len(fns) >= 10 and segments, "the pattern no longer matches the template"
    # Segments differ by their elements; a dwell function's body is its whole identity.
    dwells = [f for f in fns if f[0] == "float"]
    assert len(dwells) + len(segments) == len(fns)
    assert len(set(dwells)) == len(dwells)
    # Every function the segment table names is defined in the file, and every segment is in it.
    table = text[text.index("static const landd_segment_t segments"):text.index("static const landd_element_t")]
    named = set(re.findall(r"\b(\w+_(?:rise|fall)|segment_\d+)\b", table))
    assert set(segments) <= named
    for name in named:
        assert re.search(rf"^static (bool|float) {name}\(", text, re.M), name
    assert not re.search(r"\b20\d\d-\d\d-\d\d|\d\d:\d\d:\d\d", text), "the file carries a date or time"
