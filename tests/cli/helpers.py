"""Helpers for the CLI tests: run ``cagekit`` in-process (fast) or as a subprocess (real exit codes)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from cagekit.cli.main import main

T42F = "builtin:t42f"
CIRCLE = "circle:radius=0.15"

# A one-link right finger of length 1 at (0.25, 0): it first touches a circle of radius r whose
# centre is at distance D and polar angle phi from its base when the link is tangent to the
# circle, alpha_contact = phi - asin(r / D) (SPEC section 2: energy = tau (theta - alpha_contact)).
ONE_LINK_YAML = """\
name: one-link
fingers:
  - side: right
    base: [0.25, 0.0]
    joints:
      - {type: R, length: 1.0, range: [0.0, 3.141592653589793], torque: 2.0}
"""

# A finger whose base is raised above the palm, so that an object can overlap the *open* finger
# (lying along y = 0.2) without reaching below the palm.
RAISED_YAML = """\
name: raised
fingers:
  - side: right
    base: [0.25, 0.2]
    joints:
      - {type: R, length: 0.6, range: [0.0, 3.141592653589793]}
      - {type: R, length: 0.4, range: [0.0, 1.5707963267948966]}
"""


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    """``cagekit ARGV`` in this process; returns (exit code, stdout, stderr)."""
    try:
        rc = main(list(argv))
    except SystemExit as exc:  # argparse --help / usage errors
        rc = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    out, err = capsys.readouterr()
    return rc, out, err


def run_json(capsys, *argv: str):
    rc, out, err = run_cli(capsys, *argv)
    assert rc == 0, err
    return json.loads(out)


def run_subprocess(*argv: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """``python -m cagekit ARGV`` in a fresh interpreter."""
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "cagekit", *argv], capture_output=True, text=True,
                          timeout=timeout, env=env)


def assert_png(path) -> tuple[int, int]:
    """A readable PNG of non-zero size; returns (height, width)."""
    import matplotlib.image as mpimg

    assert path.is_file(), path
    assert path.stat().st_size > 0
    with open(path, "rb") as fh:
        assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
    img = mpimg.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100 and img.shape[2] in (3, 4)
    return img.shape[0], img.shape[1]


#: A one-design planar sweep configuration (RR, one p, d, phi; one circle; a 4 x 2 grid; 2 set points
#: per joint; no refinement stage): seconds to run, for the error and contract tests.
TINY_PLANAR_YAML = """\
topologies: [RR]
p_values: [0.25]
d_values: [0.2]
phi_values: [0.0]
objects: ["circle:radius=0.1"]
nx: 4
ny: 2
nbeta: 1
per_joint: 2
refine_top: 0
"""

