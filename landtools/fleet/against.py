"""The reference detector of a regression run (--against REF).

REF is a params file (the same harness, the file's values over each log's own), or a git
revision: its spec/ is taken out with `git archive`, generated with this tree's generator
(python3 -m generator) and a harness built from it with this tree's runtime, as mk/spec-edit.mk
builds a second gen/ and build/ (`make GEN=... BUILD=...`). Built once per revision under
OUT/.against/<commit>, reused by later runs."""
import os
import subprocess
import sys


class AgainstError(RuntimeError):
    pass


def _run(cmd, cwd, what):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        raise AgainstError(f"--against: {what} failed: {(r.stderr or r.stdout).strip().splitlines()[-1:]}")
    return r.stdout


def reference(ref, root, out):
    """{"label", "replay", "dbc", "spec", "params_file"} of the reference detector."""
    if os.path.isfile(ref):
        return {"label": f"params {os.path.basename(ref)}", "params_file": os.path.abspath(ref)}
    if ref.startswith("-"):   # no revision starts with "-": never handed to git as an option
        raise AgainstError(f"--against: '{ref}' is neither a file nor a git revision")
    sha = _run(["git", "rev-parse", "--verify", "--end-of-options", f"{ref}^{{commit}}"], root,
               f"'{ref}' is neither a file nor a git revision: git rev-parse").strip()
    d = os.path.join(out, ".against", sha[:12])
    spec, gen, build = os.path.join(d, "spec"), os.path.join(d, "gen"), os.path.join(d, "build")
    if not os.path.exists(os.path.join(build, "replay")):
        os.makedirs(d, exist_ok=True)
        tar = subprocess.run(["git", "archive", "--format=tar", sha, "spec"], cwd=root, capture_output=True)
        if tar.returncode != 0:
            raise AgainstError(f"--against: git archive {sha[:12]} spec failed: {tar.stderr.decode().strip()}")
        os.makedirs(spec, exist_ok=True)
        subprocess.run(["tar", "-x", "--strip-components=1", "-C", spec], input=tar.stdout, check=True)
        _run([sys.executable, "-m", "generator", "--spec", spec, "--out", gen], root, "generating its spec")
        _run(["make", "-s", f"GEN={gen}", f"BUILD={build}", os.path.join(build, "replay")], root,
             "building its harness")
    return {"label": f"{ref} ({sha[:12]})", "replay": os.path.join(build, "replay"),
            "dbc": os.path.join(gen, "landd.dbc"), "spec": spec}
