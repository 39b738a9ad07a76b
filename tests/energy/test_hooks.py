"""Model records must be found again by reference: Numba's on-disk cache pickles argument types that way."""

import pickle

import pytest

import cagekit.spatial.chainengine  # noqa: F401  (registers the general-chain model)
import cagekit.spatial.engine  # noqa: F401  (registers the spatial DH model)
from cagekit.energy import planar  # noqa: F401  (registers the planar chain model)
from cagekit.energy.hooks import model_record, registered_models


@pytest.mark.parametrize("cls", registered_models(), ids=lambda c: c.__name__)
def test_registered_model_records_pickle_by_reference(cls):
    # a class pickle cannot find again gives a cache miss, i.e. a recompile, in every new process
    assert pickle.loads(pickle.dumps(cls)) is cls


def test_model_record_lives_in_the_calling_module():
    Rec = model_record("Rec", "types a", "A test record.", "a : float\n    A field.\n")
    assert Rec.__module__ == __name__
    assert Rec._fields == ("types", "a")
