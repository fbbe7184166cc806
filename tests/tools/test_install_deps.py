"""make demo installs only what the demo needs (scripts/install-deps demo), make test
everything (the deps target); read through install-deps --list, which installs nothing."""
import os
import re
import subprocess

from paths import ROOT

TEST_ONLY = {"chromium", "tshark", "spin", "clang", "cppcheck", "clang-tidy", "gcc-arm-none-eabi", "valgrind",
             "libcmocka-dev", "graphviz", "qemu-system-arm", "cmake"}
VM = {"qemu-system-x86", "linux-image-amd64", "busybox-static"}


def listed(*args, **env):
    r = subprocess.run([str(ROOT / "scripts" / "install-deps"), "--list", *args], capture_output=True, text=True,
                       env=dict(os.environ, **env), timeout=30)
    assert r.returncode == 0, r.stderr
    out = dict(line.split(":", 1) for line in r.stdout.splitlines())
    return set(out["apt"].split()), out.get("package", "").strip(), set(out["pip"].split())


def test_the_demo_target_is_the_compiler_can_utils_and_the_vm_only_without_vcan():
    apt, package, pip = listed("demo", LANDD_VCAN="native")
    assert {"gcc", "make", "can-utils", "iproute2", "kmod"} == apt
    assert package == f"pip install -e {ROOT}" and pip == set()      # no test extras, no VM
    apt, package, pip = listed("demo", LANDD_VCAN="vm")
    assert apt == {"gcc", "make", "can-utils", "iproute2", "kmod"} | VM and pip == {"virtme-ng"}
    assert not apt & TEST_ONLY


def test_everything_is_still_the_deps_target():
    apt, package, pip = listed()
    assert TEST_ONLY | VM | {"can-utils"} <= apt
    assert package.endswith("[test]") and "virtme-ng" in pip


def make_n(target):
    # Outside make's own environment (make test-tools runs this): the plain dry run's lines.
    env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MFLAGS", "MAKELEVEL")}
    return subprocess.run(["make", "-n", "--no-print-directory", target], cwd=ROOT, capture_output=True, text=True,
                          env=env).stdout


def test_make_demo_installs_through_the_demo_target_and_make_test_through_deps():
    demo = make_n("demo")
    assert "scripts/install-deps demo" in demo and "scripts/install-deps\n" not in demo
    # (make -n test would run its sub-makes' loop: the rule is read instead)
    assert re.search(r"^test: deps ", (ROOT / "Makefile").read_text(), re.M)
    assert make_n("deps").strip() == "scripts/install-deps"
