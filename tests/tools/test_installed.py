"""landtools installed as a user installs it: a wheel built from a copy of this clone, into a
fresh virtual environment (no system packages: its dependencies come from the registry as
a user's would), run from a folder outside any clone. Every command of README's "The
Python tools" block runs as written there (the block is read from README.md), so the
README cannot promise a command the installed package does not do. Then what an installed
user meets when something is missing: one line naming it and how to supply it.
`make test-installed` (part of make test); about a minute, most of it pip."""
import os
import re
import shlex
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from paths import ROOT


def readme_commands():
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## The Python tools"):]
    section = section[:section.index("\n## ", 3)]
    block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
    cmds = []
    for line in block.splitlines():
        line = re.sub(r"\s+#\s.*$", "", line).strip()
        if line:
            cmds.append(line)
    return cmds


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("installed")
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    src = tmp / "landd"
    for name in files:
        p = ROOT / name
        if p.is_file() and not name.startswith("build/"):
            (src / name).parent.mkdir(parents=True, exist_ok=True)
            (src / name).write_bytes(p.read_bytes())
    dist = tmp / "dist"
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(dist), str(src)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    wheel = next(dist.glob("landtools-*.whl"))
    env_dir = tmp / "venv"
    venv.create(env_dir, system_site_packages=False, with_pip=True)
    work = tmp / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("LANDD_", "PYTHON", "VIRTUAL_ENV"))}
    env.update(PATH=f"{env_dir / 'bin'}{os.pathsep}{env['PATH']}", XDG_CACHE_HOME=str(tmp / "cache"),
               VIRTUAL_ENV=str(env_dir))
    return dict(tmp=tmp, wheel=wheel, bin=env_dir / "bin", work=work, env=env, src=src)


def sh(inst, cmd, **kw):
    return subprocess.run(["bash", "-c", cmd], cwd=inst["work"], env=inst["env"], capture_output=True, text=True,
                          **kw)


def test_every_command_of_the_readme_runs_installed_outside_a_clone(installed):
    cmds = readme_commands()
    assert cmds[0].startswith("pip install "), cmds[0]    # the README's install line, with the wheel built here
    r = sh(installed, f"python3 -m pip install -q {shlex.quote(str(installed['wheel']))}")
    assert r.returncode == 0, r.stdout + r.stderr
    where = sh(installed, "python3 -c 'import landtools; print(landtools.__file__)'").stdout
    assert where.startswith(str(installed["bin"].parent)), where
    # my.ulg: the README's stand-in for a user's PX4 log, a small synthetic one.
    r = sh(installed, "python3 -c 'from landtools.px4log import synth; synth.flight(\"my.ulg\")'")
    assert r.returncode == 0, r.stderr
    for cmd in cmds[1:]:
        r = sh(installed, cmd, timeout=300)
        assert r.returncode == 0, f"{cmd}: exit {r.returncode}\n{r.stdout}\n{r.stderr}"
        assert "Traceback" not in r.stderr, f"{cmd}\n{r.stderr}"
        assert r.stdout.strip() or r.stderr.strip(), f"{cmd}: said nothing"
        for out in re.findall(r"(?:-o|--out) (\S+)", cmd):
            p = installed["work"] / out
            assert p.exists() and (p.is_dir() or p.stat().st_size > 0), f"{cmd}: no {out}"
        assert not list(installed["work"].glob(".*.*")), f"{cmd}: left a temporary file"
    assert "0.1" in sh(installed, "landtools --version").stdout
    # The harness was compiled from the package's sources, in the user's cache, not a clone's build/.
    assert list((installed["tmp"] / "cache" / "landtools").glob("*/replay"))


def _one_line_error(r, *words):
    assert r.returncode == 2, r.stdout + r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_what_is_missing_is_named_with_how_to_supply_it(installed):
    if not (installed["bin"] / "landtools").exists():
        r = sh(installed, f"python3 -m pip install -q {shlex.quote(str(installed['wheel']))}")
        assert r.returncode == 0, r.stderr
    # LANDD_ROOT naming no clone: said, not silently ignored.
    _one_line_error(sh(installed, "LANDD_ROOT=/nonexistent landtools flight log -o x.log"), "LANDD_ROOT",
                    "/nonexistent")
    assert not (installed["work"] / "x.log").exists()
    # An option whose extra is not installed names the extra.
    _one_line_error(sh(installed, "landtools replay my.ulg --dask tcp://127.0.0.1:1"), "landtools[dask]", "--dask")
    _one_line_error(sh(installed, "landtools replay my.ulg --against main"), "landtools[against]", "--against")
    # A failing command leaves no output file.
    r = sh(installed, "landtools flight log --scenario no-such -o bad.log")
    assert r.returncode != 0 and not (installed["work"] / "bad.log").exists()
    # LANDD_ROOT naming a clone: that clone's spec is read (the version line says where from).
    r = sh(installed, f"LANDD_ROOT={shlex.quote(str(installed['src']))} landtools --version")
    assert str(installed["src"]) in r.stdout, r.stdout + r.stderr
    # The harness without a C compiler: one line naming what to install or set.
    r = sh(installed, f"XDG_CACHE_HOME={shlex.quote(str(installed['tmp'] / 'nocache'))} CC=/nonexistent/cc "
                      "landtools plot normal.log -o again.png")
    assert r.returncode != 0 and "LANDD_ROOT" in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not (installed["work"] / "again.png").exists()
