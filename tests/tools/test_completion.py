"""Shell completion through argcomplete's own protocol (what its bash hook does: the line
in COMP_LINE/COMP_POINT, _ARGCOMPLETE set, the candidates written to a file): the command
names, then each command's own options and choices, and the console scripts' own."""
import os
import subprocess
import sys

from landtools import cli
from paths import ROOT

import argcomplete  # noqa: F401  (a test extra: missing, this file fails rather than skips)


def complete(line, script="main", tmp_path=None):
    out = tmp_path / "candidates"
    env = dict(os.environ, _ARGCOMPLETE="1", COMP_LINE=line, COMP_POINT=str(len(line)),
               _ARGCOMPLETE_STDOUT_FILENAME=str(out), PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-c", f"import sys; from landtools import cli; sys.exit(cli.{script}())"],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return set(out.read_text().replace("\013", " ").split())


def test_the_command_names(tmp_path):
    assert set(cli.COMMANDS) | {"help"} <= complete("landtools ", tmp_path=tmp_path)
    assert complete("landtools fl", tmp_path=tmp_path) == {"flight"}


def test_a_commands_own_options_and_choices(tmp_path):
    assert {"list", "log", "play"} <= complete("landtools flight ", tmp_path=tmp_path)
    assert complete("landtools flight log --sc", tmp_path=tmp_path) == {"--scenario"}
    assert complete("landtools flight log --scenario fw_", tmp_path=tmp_path) == {"fw_landing", "fw_hand_launch"}
    assert {"--no-png", "--no-resume"} == complete("landtools replay my.ulg --no-", tmp_path=tmp_path)


def test_the_console_scripts_complete_their_own_command(tmp_path):
    assert "--once" in complete("landmon --o", script="monitor", tmp_path=tmp_path)
    assert {"save", "load", "list", "get", "set"} <= complete("landparam ", script="param", tmp_path=tmp_path)

