"""Make the shared fixtures of tests/common.py available to every test module.

Property tests (hypothesis) run derandomized: the same examples on every run, so a CI result is
reproducible (set HYPOTHESIS_PROFILE=explore for fresh random examples when hunting bugs).
"""

import os

from hypothesis import settings

from tests.common import any_shape, hand_t42f, left_finger, right_finger

# The shared fixtures, made visible to every test module.
__all__ = ["any_shape", "hand_t42f", "left_finger", "right_finger"]

# The first-run notice of a kernel compile (cagekit._compile_notice) would add a line to the stderr of
# whichever test compiles first on a fresh clone; tests/test_compile_notice.py tests it on its own.
os.environ.setdefault("CAGEKIT_NO_COMPILE_NOTICE", "1")

settings.register_profile("ci", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
