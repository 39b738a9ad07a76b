"""The result types and the normalisation rule of :mod:`cagekit.metrics.results`."""

import dataclasses

import numpy as np

from cagekit.metrics.results import ObjectScore, ObjectSummary, normalised_sum
from cagekit.metrics.scores import ObjectScore as ScoresObjectScore


def test_normalised_sum_divides_and_gives_zero_without_poses():
    assert normalised_sum(3.0, 2) == 1.5
    assert normalised_sum(3.0, 0) == 0.0


def test_object_score_starts_with_the_summary_fields():
    assert ScoresObjectScore is ObjectScore
    assert issubclass(ObjectScore, ObjectSummary)
    names = [f.name for f in dataclasses.fields(ObjectScore)]
    assert names[:5] == ["object", "Q", "H_O", "mean_radius", "mean_cage_radius"]
    o = ObjectScore("circle:radius=0.1", 4, 0.5, 0.25, 0.125, np.zeros(1), np.zeros(1))
    assert (o.object, o.Q, o.dims, o.normalisation) == ("circle:radius=0.1", 4, 3, "workspace")
