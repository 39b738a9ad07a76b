"""The first-run notice: one line on stderr when Numba compiles cagekit's kernels, silent when cached."""

from __future__ import annotations

import os
import subprocess
import sys
import types

from cagekit import _compile_notice

# A small kernel: compiling it takes a second, not the engine's minute.
SNIPPET = ("import cagekit\n"
           "from cagekit.geometry.kernels import segments_intersect\n"
           "assert segments_intersect(0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0)\n")


def _run(cache_dir, *, silence: bool = False) -> str:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    env.pop(_compile_notice.ENV_VAR, None)  # tests/conftest.py silences it for the rest of the suite
    if silence:
        env[_compile_notice.ENV_VAR] = "1"
    p = subprocess.run([sys.executable, "-c", SNIPPET], env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout == ""
    return p.stderr


def test_notice_on_a_cold_cache_once_then_silent(tmp_path):
    err = _run(tmp_path / "numba")
    assert err.splitlines().count(_compile_notice.MESSAGE) == 1, err
    assert _run(tmp_path / "numba") == ""  # loaded from the cache: nothing compiled, nothing said


def test_environment_variable_silences_the_notice(tmp_path):
    assert _compile_notice.MESSAGE not in _run(tmp_path / "numba", silence=True)


def test_only_cagekit_kernels_count(monkeypatch, capsys):
    monkeypatch.delenv(_compile_notice.ENV_VAR, raising=False)
    monkeypatch.setattr(_compile_notice, "_shown", False)

    def dispatcher(module):
        return types.SimpleNamespace(py_func=types.SimpleNamespace(__module__=module))

    _compile_notice._on_compile({"dispatcher": dispatcher("numpy.linalg")})
    _compile_notice._on_compile({"dispatcher": dispatcher("cagekitty")})
    assert capsys.readouterr().err == ""
    _compile_notice._on_compile({"dispatcher": dispatcher("cagekit.energy.engine")})
    _compile_notice._on_compile({"dispatcher": dispatcher("cagekit.metrics.kernels")})
    assert capsys.readouterr().err == _compile_notice.MESSAGE + "\n"
    assert os.environ.get(_compile_notice.ENV_VAR) == "1"  # worker processes started later stay quiet
