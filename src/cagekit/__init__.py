"""cagekit: whole-hand caging manipulation with back-drivable, position-controlled hands.

The object's motion inside the hand is predicted from the potential energy the hand's motors store
when the object displaces them (see the documentation's page The model, The energy forward model).  Models are immutable data classes;
computation is done by functions over whole arrays of poses and set points.
"""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cagekit")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0+local"

from cagekit import _compile_notice

_compile_notice.install()  # one line on stderr when the kernels compile (the first run)

from cagekit.errors import CagekitError, UserError
from cagekit.geometry import SHAPE_API
from cagekit.geometry.shapes import Shape, circle, egg, parse_object, polygon, rectangle, square
from cagekit.kinematics.model import Finger, Hand, Joint
from cagekit.kinematics.handfile import load_hand

__all__ = ["__version__", "CagekitError", "UserError", *SHAPE_API, "Joint", "Finger", "Hand", "load_hand"]
