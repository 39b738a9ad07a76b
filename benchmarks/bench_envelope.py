"""Exact spatial forces (:func:`cagekit.spatial.envelope.envelope_forces`: the engine at the pose, then the polish and
the contact multipliers) against stencil forces (the engine at the 13 stencil poses, central differences), per
input, on each finger of a hand at one pose, both measured in this run.  Prints one JSON line per finger.

Usage: python benchmarks/bench_envelope.py [--hand spatial:allegro] [--cube 0.8] [--pose 31] [--inputs 2000]
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from cagekit.energy.gradients import gradient6  # noqa: E402
from cagekit.spatial.engine import default_sizes, finger_energy  # noqa: E402
from cagekit.spatial.envelope import envelope_forces  # noqa: E402
from cagekit.spatial.field import Workspace, stencil_poses  # noqa: E402
from cagekit.spatial.handfile import load_spatial_hand  # noqa: E402
from cagekit.spatial.objects import parse_solid  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hand", default="spatial:allegro")
    ap.add_argument("--cube", type=float, default=0.8)
    ap.add_argument("--pose", type=int, default=31, help="flat index in the test workspace (3 x 3 x 2, 2 orientations)")
    ap.add_argument("--inputs", type=int, default=2000)
    a = ap.parse_args()
    hand = load_spatial_hand(a.hand)
    solid = parse_solid(f"cube:side={a.cube}")
    pose = Workspace.study(solid, n=(3, 3, 2), n_orient=2).flat[a.pose]
    st = stencil_poses(pose[None], 0.025, solid.radius)[0]
    rng = np.random.default_rng(0)
    for k, f in enumerate(hand.fingers):
        if getattr(f, "coupling", None) is not None:
            continue
        sz = default_sizes(f, 1500)
        th = f.lo + rng.random((a.inputs, f.n_joints)) * (f.hi - f.lo)
        envelope_forces(f, solid, pose, th[:2], sizes=sz)  # compiled before timing
        finger_energy(f, solid, st, th[:2], sizes=sz, independent=True)
        t = time.perf_counter()
        E, _ = finger_energy(f, solid, st, th, sizes=sz, independent=True)
        gradient6(E[:, None, :], np.ones((1, 13), dtype=bool), 0.025)
        t_stencil = time.perf_counter() - t
        t = time.perf_counter()
        E1, F, ok = envelope_forces(f, solid, pose, th, sizes=sz)
        t_env = time.perf_counter() - t
        contact = E1 > 0
        print(json.dumps({"hand": a.hand, "finger": k, "joints": f.n_joints, "inputs": a.inputs,
                          "in_contact": int(contact.sum()), "defined_in_contact": int((ok & contact).sum()),
                          "stencil_s": round(t_stencil, 3), "envelope_s": round(t_env, 3),
                          "speedup": round(t_stencil / t_env, 2)}), flush=True)


if __name__ == "__main__":
    main()
