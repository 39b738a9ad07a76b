"""Run benchmarks against two versions of the source, alternated in one run, and print the time ratios.

Each benchmark script (one JSON object on stdout) runs ``--repeat`` times with ``PYTHONPATH=OLD`` and with
``PYTHONPATH=NEW``, alternately (these machines are noisy; alternation spreads the noise over both).  Every
numeric leaf whose key names a time (``*_s``, ``*_ms``, ``*time*``, ``seconds``) is collected; the result is,
per benchmark and key, the median over repeats of each version and ``ratio = new / old`` (> 1: slower).
Compile-time keys (``warmup``, ``compile``), targets and rates (``*_per_s``) are left out.

Usage: python benchmarks/compare_versions.py OLD_SRC NEW_SRC [--repeat 3] -- "bench_engine.py" "bench_metric.py --per-joint 4" ...
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _times(obj, prefix="") -> dict[str, float]:
    out = {}
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(_times(v, f"{prefix}{k}."))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out.update(_times(v, f"{prefix}{i}."))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        key = prefix[:-1]
        last = key.rsplit(".", 1)[-1]
        timed = (last.endswith(("_s", "_ms")) and not last.endswith("_per_s")) or "time" in last or last == "seconds"
        if timed and not any(w in key for w in ("warmup", "warm_up", "compile", "target")):
            out[key] = float(obj)
    return out


def _run(src: str, script: str) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=src)
    argv = [sys.executable, str(HERE / shlex.split(script)[0]), *shlex.split(script)[1:]]
    res = subprocess.run(argv, env=env, capture_output=True, text=True, check=True)
    # one JSON object, or several written one after another (progress objects, then the result)
    dec, text, pos, objs = json.JSONDecoder(), res.stdout, 0, []
    while True:
        while pos < len(text) and text[pos].isspace():
            pos += 1
        if pos >= len(text):
            break
        obj, pos = dec.raw_decode(text, pos)
        objs.append(obj)
    return _times(objs[0] if len(objs) == 1 else objs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("benchmarks", nargs="+")
    a = ap.parse_args()
    report = {"old": a.old, "new": a.new, "repeat": a.repeat, "benchmarks": {}}
    for script in a.benchmarks:
        runs: dict[str, list[dict[str, float]]] = {"old": [], "new": []}
        for i in range(a.repeat):
            order = ("old", "new") if i % 2 == 0 else ("new", "old")
            for which in order:
                runs[which].append(_run(getattr(a, which), script))
        keys = sorted(set(runs["old"][0]) & set(runs["new"][0]))
        rows = {}
        for k in keys:
            o = statistics.median(r[k] for r in runs["old"])
            n = statistics.median(r[k] for r in runs["new"])
            rows[k] = {"old": o, "new": n, "ratio": (n / o) if o > 0 else None}
        report["benchmarks"][script] = rows
        print(json.dumps({script: rows}), file=sys.stderr)
    json.dump(report, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
