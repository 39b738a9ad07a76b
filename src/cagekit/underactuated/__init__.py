"""Under-actuated, tendon-driven fingers (docs: The model, Under-actuated fingers and passive caging).

* :mod:`~cagekit.underactuated.tendon`: free swing, tendon excursion, the unobstructed rest,
  constructors of coupled fingers and passive hands;
* :mod:`~cagekit.underactuated.closing`: closing along the free-swing path until first contact;
* :mod:`~cagekit.underactuated.passive`: the passive-caging score c_T (its design space in
  :mod:`~cagekit.underactuated.passive_space`, its kernels in ``passive_contact`` and ``passive_cage``);
* :mod:`~cagekit.underactuated.energy`: the energy model of coupled fingers (fast and reference);
* :mod:`~cagekit.underactuated.cagespace`: caging configurations and the caged object-contact space;
* :mod:`~cagekit.underactuated.casestudy`: a tendon finger closing against a static thumb.

Coupled fingers are declared in hand files with a ``coupling`` section
(:mod:`cagekit.kinematics.handfile`); built-ins ``builtin:t42`` and ``builtin:t42b``.
"""

from cagekit.underactuated.closing import ClosingResult, close_finger
from cagekit.underactuated.passive import (DEFAULT_RADII, PASSIVE_TABLE, PassiveDesign, PassiveGrid,
                                           passive_cage_map, passive_cage_quality, passive_cage_score,
                                           passive_cage_scores, passive_config, passive_design_space,
                                           passive_designs, score_passive, score_passive_many)
from cagekit.underactuated.tendon import (default_tension, free_swing, free_swing_config, tendon_excursion,
                                          tendon_finger, tendon_hand, tendon_range, unobstructed)

__all__ = ["free_swing", "free_swing_config", "tendon_excursion", "tendon_range", "default_tension", "unobstructed",
           "tendon_finger", "tendon_hand", "close_finger", "ClosingResult", "PassiveGrid", "PassiveDesign",
           "PASSIVE_TABLE", "DEFAULT_RADII", "passive_design_space", "passive_designs", "passive_config",
           "passive_cage_score", "passive_cage_scores", "passive_cage_quality", "passive_cage_map", "score_passive",
           "score_passive_many"]
