"""Manipulation metrics (docs: The model, The metrics): the inscribed-ball manipulability radius and the design scores."""

from cagekit.metrics.ball import (inscribed_ball_radius, inscribed_ball_radius_batch, minkowski_ball_radius,
                                  minkowski_ball_radius_batch)

__all__ = ["inscribed_ball_radius", "inscribed_ball_radius_batch", "minkowski_ball_radius",
           "minkowski_ball_radius_batch", "MetricResult", "ObjectScore", "hand_scores", "field_scores"]


def __getattr__(name):  # the scores pull in the energy engine: import them on first use
    if name in ("MetricResult", "ObjectScore", "hand_scores", "field_scores"):
        from cagekit.metrics import scores

        return getattr(scores, name)
    raise AttributeError(name)
