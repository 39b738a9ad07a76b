"""One line on stderr when Numba compiles cagekit's kernels, so a first run's silent minute is explained.

cagekit's kernels are ``numba.njit(cache=True)`` functions: the first call compiles them (a minute or
two for the energy engine and the metric kernels together, more on a busy machine) and writes the machine code to Numba's
on-disk cache (``__pycache__`` next to the sources, or ``NUMBA_CACHE_DIR``); later runs load it in a
second or two.  A listener on Numba's ``numba:compile`` event, which Numba fires only when a kernel is
really compiled (not when it is loaded from the cache), prints :data:`MESSAGE` once per process, the
first time a function of a ``cagekit`` module is compiled.  Setting ``CAGEKIT_NO_COMPILE_NOTICE`` to a
non-empty value silences it; once it has been printed it is set, so that worker processes started
afterwards (sweeps) do not repeat it.
"""

from __future__ import annotations

import os
import sys

__all__ = ["MESSAGE", "ENV_VAR", "install"]

#: The notice, printed on stderr.
MESSAGE = ("cagekit: compiling the numerical kernels (first run only: a minute or two; cached for later runs)")
#: Environment variable that silences the notice.
ENV_VAR = "CAGEKIT_NO_COMPILE_NOTICE"

_installed = False
_shown = False


def _is_cagekit(data) -> bool:
    dispatcher = (data or {}).get("dispatcher") if isinstance(data, dict) else None
    func = getattr(dispatcher, "py_func", None)
    module = getattr(func, "__module__", None) or ""
    return module == "cagekit" or module.startswith("cagekit.")


def _on_compile(data) -> None:
    global _shown
    if _shown or os.environ.get(ENV_VAR) or not _is_cagekit(data):
        return
    _shown = True
    os.environ[ENV_VAR] = "1"
    try:
        print(MESSAGE, file=sys.stderr, flush=True)
    except (OSError, ValueError):  # stderr closed: the notice is not worth failing for
        pass


def install() -> None:
    """Register the listener on Numba's compile event (idempotent; a no-op without the event API)."""
    global _installed
    if _installed:
        return
    _installed = True
    try:
        from numba.core import event
    except ImportError:  # pragma: no cover - very old or very new Numba
        return

    class _Listener(event.Listener):
        def on_start(self, ev) -> None:
            _on_compile(ev.data)

        def on_end(self, ev) -> None:
            pass

    event.register("numba:compile", _Listener())
