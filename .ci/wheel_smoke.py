"""Smoke test of an installed wheel, run by `make wheel-check` with the fresh venv's Python, outside the source tree.

Checks that cagekit comes from the venv (not the checkout), that every module imports without the optional
extras, that the package data (py.typed, built-in hands) is there, and that the `cagekit` command computes:
one energy evaluation compiles the engine's kernels in site-packages (the first-run notice on stderr).
"""

from __future__ import annotations

import importlib
import os
import pkgutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import cagekit
from cagekit.kinematics.handfile import builtin_hands
from cagekit.spatial import builtin_spatial_hands, load_spatial_hand

venv = Path(sys.prefix).resolve()
assert Path(cagekit.__file__).resolve().is_relative_to(venv), f"cagekit imported from {cagekit.__file__}, not {venv}"
modules = [m.name for m in pkgutil.walk_packages(cagekit.__path__, "cagekit.") if not m.name.endswith("__main__")]
for name in modules:
    importlib.import_module(name)
assert resources.files("cagekit").joinpath("py.typed").is_file(), "py.typed missing from the wheel"
hands = builtin_hands()
assert "t42f" in hands and "allegro" in builtin_spatial_hands()
for name in hands:
    cagekit.load_hand(f"builtin:{name}")
load_spatial_hand("spatial:allegro")

exe = Path(sys.executable).with_name("cagekit")
env = {k: v for k, v in os.environ.items() if k != "CAGEKIT_NO_COMPILE_NOTICE"}
p = subprocess.run([str(exe), "energy", "builtin:t42f", "--object", "circle:radius=0.15", "--pose=0.1,0.5",
                    "--setpoint=2.0,0.5,2.0,0.5"], capture_output=True, text=True, env=env, timeout=600)
assert p.returncode == 0, p.stderr
assert p.stdout.splitlines()[-2].startswith("hand "), p.stdout
if "NUMBA_CACHE_DIR" not in env:  # a fresh install has an empty kernel cache: the notice must say so
    from cagekit._compile_notice import MESSAGE

    assert MESSAGE in p.stderr.splitlines(), p.stderr
print(f"wheel OK: cagekit {cagekit.__version__} from {Path(cagekit.__file__).parent}, {len(modules)} modules, "
      f"{len(hands)} planar built-in hands; `cagekit energy` ran ({'notice shown' if 'compiling' in p.stderr else 'cached'})")
