"""Wheel-soil contact (terramechanics) of a rigid wheel on loose soil: pure numpy.

The model is Ishigami, Miwa, Nagatani & Yoshida's wheel-soil contact model with a bulldozing
side force (see ``docs/model.md``). This package imports neither pybullet nor gymnasium.
"""

from .contact_model import CONTACT_MODELS, PAPER_MODEL, ContactModel
from .forces import (
    BULLDOZING_FADE_RAD,
    QUADRATURE_NODES,
    STANDARD_GRAVITY_M_S2,
    ContactForces,
    contact_forces,
    contact_forces_numpy,
    free_rolling_slip,
    static_sinkage,
)
from .kinematics import V_EPS_M_S, relax_slip, rolling_direction, slip_angle, slip_ratio
from .soil import SOIL_PRESETS, SoilParameters, WheelGeometry

__all__ = [
    "CONTACT_MODELS",
    "PAPER_MODEL",
    "ContactModel",
    "BULLDOZING_FADE_RAD",
    "QUADRATURE_NODES",
    "STANDARD_GRAVITY_M_S2",
    "ContactForces",
    "contact_forces",
    "contact_forces_numpy",
    "free_rolling_slip",
    "static_sinkage",
    "V_EPS_M_S",
    "relax_slip",
    "rolling_direction",
    "slip_angle",
    "slip_ratio",
    "SOIL_PRESETS",
    "SoilParameters",
    "WheelGeometry",
]
