"""The Python side is one installable package: `pip install .` into a fresh virtual
environment gives working commands, and nothing in the repository reaches a module by
editing sys.path or loading a file by hand (tests and tools import the package)."""
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from landtools import cli

ROOT = Path(__file__).resolve().parents[2]
# Spelled in pieces so that this file does not contain what it looks for.
FORBIDDEN = ("sys.path." + "insert", "sys.path." + "append", "SourceFile" + "Loader")


def test_no_file_edits_sys_path_or_loads_a_script_by_hand():
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    assert "landtools/cli.py" in files            # the listing is of this repository
    found = []
    for name in files:
        try:
            text = (ROOT / name).read_text(errors="ignore")
        except (IsADirectoryError, FileNotFoundError):
            continue
        found += [f"{name}: {w}" for w in FORBIDDEN if w in text]
    assert not found, found


@pytest.mark.slow  # make check leaves it out; make test runs it
def test_pip_install_into_a_fresh_venv_gives_working_commands(tmp_path):
    # A copy of the checkout without build/: setuptools writes its build/ and egg-info
    # into the source tree, and that tree is then also what a clean clone has.
    src = tmp_path / "landd"
    shutil.copytree(ROOT, src, ignore=shutil.ignore_patterns(".git", "build", "*.egg-info", "__pycache__",
                                                              ".pytest_cache"))
    env_dir = tmp_path / "venv"
    # System site packages: the dependencies are there already, pip fetches only the
    # build backend (setuptools) into its isolated build environment.
    venv.create(env_dir, system_site_packages=True, with_pip=True)
    bin_ = env_dir / "bin"
    r = subprocess.run([str(bin_ / "python"), "-m", "pip", "install", "-q", str(src)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    for script in ("landtools", "landmon", "landplot", "landparam"):
        assert (bin_ / script).is_file(), script

    outside = tmp_path / "elsewhere"
    outside.mkdir()
    where = subprocess.run([str(bin_ / "python"), "-c", "import landtools; print(landtools.__file__)"], cwd=outside,
                           capture_output=True, text=True, check=True).stdout.strip()
    assert where.startswith(str(env_dir)), where  # the installed copy, not the checkout's

    h = subprocess.run([str(bin_ / "landtools"), "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and all(c in h.stdout for c in ("monitor", "plot", "param", "flight", "ulog2can",
                                                             "replay", "compare")), h.stdout + h.stderr
    # In a checkout (here the copy) the commands find its spec/ and gen/ ...
    log = tmp_path / "normal.log"
    with open(log, "w") as f:
        r = subprocess.run([str(bin_ / "landtools"), "flight", "log", "--scenario", "normal"], cwd=src, stdout=f,
                           stderr=subprocess.PIPE, text=True)
    assert r.returncode == 0, r.stderr
    back = subprocess.run([str(bin_ / "python"), "-c",
                           "import sys; from landtools import candump; fs = candump.read_file(sys.argv[1]); "
                           "print(len(fs), len({f.id for f in fs}))", str(log)],
                          cwd=outside, capture_output=True, text=True, check=True).stdout.split()
    assert int(back[0]) > 9000 and int(back[1]) == 6        # ~21 s of the six input frames
    # Outside one: tests/tools/test_installed.py (the package's own copy, or LANDD_ROOT).


def test_vcan_tests_import_the_package():
    """tests/vcan runs only where vcan0 exists (a VM here); its modules must still import.
    The loopback interface stands in for vcan0 so collection gets past the bus check,
    which also wants the node built."""
    assert subprocess.run(["make", "-s", "-C", str(ROOT), "build/landd"]).returncode == 0
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "tests/vcan"], cwd=ROOT,
                       env=dict(os.environ, LANDD_VCAN_IFACE="lo"), capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert " collected" in r.stdout and "error" not in r.stdout.lower(), r.stdout


def test_every_command_imports_and_answers_help(capsys):
    for name in cli.COMMANDS:
        with pytest.raises(SystemExit) as e:
            cli.main([name, "--help"])
        assert e.value.code == 0, name
        assert "usage:" in capsys.readouterr().out, name
    assert cli.main(["no-such-command"]) == 2
    assert "unknown command 'no-such-command'" in capsys.readouterr().err


def test_version_help_command_and_pcap_subcommand(capsys, tmp_path):
    import landtools
    assert cli.main(["--version"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"landtools {landtools.__version__} ") and str(ROOT) in out
    with pytest.raises(SystemExit) as e:
        cli.main(["help", "flight"])
    assert e.value.code == 0 and "landtools flight" in capsys.readouterr().out
    log = tmp_path / "a.log"
    log.write_text("(0000000001.000000) vcan0 100#0102\n")
    assert cli.main(["pcap", str(log), "-o", str(tmp_path / "a.pcap")]) == 0
    assert (tmp_path / "a.pcap").stat().st_size > 24
    assert "pcap" in cli.usage() and "LANDD_ROOT" in cli.usage()


def test_landd_root_naming_no_clone_is_one_clear_error(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("LANDD_ROOT", str(tmp_path))
    assert cli.main(["flight", "log", "-o", str(tmp_path / "x.log")]) == 2
    err = capsys.readouterr().err
    assert "LANDD_ROOT" in err and str(tmp_path) in err and err.count("\n") == 1
    assert not (tmp_path / "x.log").exists()
