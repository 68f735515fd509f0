"""flutter-env: the airfoil-segment flutter model of Zelenyy & Bunyakin (2017)
as a physics library and a Gymnasium environment for active flutter control."""

from .geometry import Airfoil, GeometryError

__version__ = "0.1.0"
__all__ = ["Airfoil", "GeometryError", "__version__"]
