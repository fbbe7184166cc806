"""The wheel carries what the tools need from the clone it is built from (landtools/checkout.py):
the spec, the generated DBC and Wireshark dissector, and the C sources of build/replay,
copied into landtools/_data at build time, so that an installed landtools works outside
a clone with the same spec its harness is built from. The rest of the metadata:
pyproject.toml."""
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
# (folder, patterns): what landtools/_data holds, relative to the clone.
DATA = [("spec", ["**/*.yaml"]), ("gen", ["landd.dbc", "landd_params.dbc", "landd.lua", "*.c", "*.h"]),
        ("runtime/core", ["*.c", "*.h"]), ("runtime/node", ["*.c", "*.h"]), ("runtime/linux", ["*.c", "*.h"]),
        ("runtime/host", ["*.c", "*.h"]), ("runtime/dronecan", ["*.c", "*.h"]),
        ("tools", ["*.c", "*.h"]), ("dsdl", ["**/*.uavcan"])]


class BuildWithData(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):    # an editable install reads the clone itself
            return
        dest = Path(self.build_lib) / "landtools" / "_data"
        shutil.rmtree(dest, ignore_errors=True)
        n = 0
        for folder, patterns in DATA:
            for pat in patterns:
                for src in sorted((HERE / folder).glob(pat)):
                    to = dest / folder / src.relative_to(HERE / folder)
                    to.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copy2(src, to)
                    n += 1
        if not (dest / "spec" / "landd.yaml").is_file() or not (dest / "gen" / "landd.dbc").is_file():
            raise SystemExit(f"landtools: {HERE} lacks spec/landd.yaml or gen/landd.dbc: build the wheel from a "
                             "landd clone (or its sdist)")


setup(cmdclass={"build_py": BuildWithData})
