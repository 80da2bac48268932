"""Options of the wheel-soil contact model beyond the paper's, as one frozen dataclass.

The paper's model (:data:`PAPER_MODEL`, every option off) is the default everywhere: its
results are unchanged operation for operation. Each option is one mechanism that measured
single-wheel trials show the paper's model missing (``docs/model.md``, "Beyond the paper", has
the derivations; ``docs/experiments/single_wheel_data.md`` the ablation on the data):

* ``lateral_displacement="slip_velocity"``: the lateral shear displacement is the lateral slip
  velocity times the time a soil element spends under the wheel, ``j_y = r (theta_f - theta)
  v_y / max(r omega, v_x)`` = ``r (theta_f - theta)(1 - max(s, 0)) tan(beta)``. Driving (s >= 0)
  this is the paper's eq. 9; skidding, the element passes under the wheel at the travel speed
  v_x, not at (1 - s) times it (the paper's factor 1 - s reaches 2 for a locked wheel).
* ``shear_direction="resultant"``: Janosi's law on the resultant shear displacement, the shear
  stress along it (Wong's combined shear; the data set's authors use the slip-velocity
  direction): ``tau_i = tau_max (1 - exp(-q)) (j_i / k_i) / q`` with ``q = |(j_x / k_x, j_y /
  k_y)|``. A wheel that slides sideways has less left for traction, and the reverse.
* ``skid_bulldozing`` (>= 0): a skidding wheel pushes a heap of soil ahead of it. Hegedus's
  passive resistance of a blade as deep as the sinkage, over the wheel width, ramped in with
  the rim's slip against the ground along the heading, (v_x - r omega) / V = -s cos(beta):
  ``F = skid_bulldozing * max(-s, 0) cos(beta) * b * D1 (c z + D2 rho g z^2 / 2)``, against
  the rolling direction. 0 is off; 1 is the full blade resistance for a locked wheel at 0 deg.
* ``skid_sinkage`` (>= 0): the sinkage exponent's skid term, ``+ skid_sinkage * max(-s, 0)``
  on top of the soil's symmetric ``n1 |s|`` (the data set's authors fit separate slip and skid
  exponents, n1 and n2): a braked wheel digs in deeper than a driven one.
* ``slip_angle_sinkage`` (>= 0): the sinkage exponent grows with the slip angle as it does with
  slip (Ding et al.'s n = n0 + n1 s, extended): ``n + n1 |s| + slip_angle_sinkage |sin beta|``,
  so that a wheel sliding sideways, whose side face cuts a trench, sinks deeper under the same
  load.
* ``side_face="full"``: the bulldozing pressure acts on the whole sunk part of the side face,
  the circular segment of depth z from -theta_f to theta_f, slice by slice (width r cos theta
  d theta, depth h(theta)), instead of the paper's eq. 12 over the contact arc theta_r..theta_f
  with the arm (r - h cos theta).
* ``side_face_scaling="sin_beta"``: the side face's force scales with sin(beta), the part of
  the travel that is sideways (the face ploughs a trench as wide as the travel's lateral
  component), instead of the paper's tanh(beta / 2 deg) fade, which is full from 5 deg on.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from ..validation import bounded

__all__ = ["ContactModel", "PAPER_MODEL", "CALIBRATED_CMU_MODEL", "CONTACT_MODELS",
           "N_MODEL_PARAMETERS", "OPTION_LIMITS",
           "model_parameters", "resolve_contact_model"]

_LATERAL = ("paper", "slip_velocity")
_SHEAR = ("per_axis", "resultant")
_SIDE_FACE = ("paper", "full")
_SIDE_SCALING = ("fade", "sin_beta")
#: Largest value of each numeric option (each is >= 0, 0 is off); a calibration fits them
#: within [0, limit] (rover_env.terramechanics.single_wheel.MODEL_FIT_BOUNDS).
OPTION_LIMITS = {"skid_bulldozing": 5.0, "skid_sinkage": 2.0, "slip_angle_sinkage": 2.0}
#: Columns the options add to the kernel's parameter row (:func:`model_parameters`).
N_MODEL_PARAMETERS = 7


@dataclass(frozen=True)
class ContactModel:
    """Which mechanisms the wheel-soil model includes beyond the paper's (module docstring).

    Attributes:
        lateral_displacement: ``"paper"`` (eq. 9) or ``"slip_velocity"``.
        shear_direction: ``"per_axis"`` (eq. 7 on each axis) or ``"resultant"``.
        skid_bulldozing: weight of the soil heap ahead of a skidding wheel, in [0, 5].
        skid_sinkage: skid term of the sinkage exponent, in [0, 2].
        slip_angle_sinkage: slip-angle term of the sinkage exponent, in [0, 2].
        side_face: ``"paper"`` (eq. 12) or ``"full"``.
        side_face_scaling: ``"fade"`` (tanh(beta / 2 deg)) or ``"sin_beta"``.
    """

    lateral_displacement: str = "paper"
    shear_direction: str = "per_axis"
    skid_bulldozing: float = 0.0
    skid_sinkage: float = 0.0
    slip_angle_sinkage: float = 0.0
    side_face: str = "paper"
    side_face_scaling: str = "fade"

    def __post_init__(self) -> None:
        for name, allowed in (("lateral_displacement", _LATERAL), ("shear_direction", _SHEAR),
                              ("side_face", _SIDE_FACE), ("side_face_scaling", _SIDE_SCALING)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name}={getattr(self, name)!r} is invalid: must be one of "
                                 f"{list(allowed)}")
        for name, high in OPTION_LIMITS.items():
            object.__setattr__(self, name, bounded(name, getattr(self, name), 0.0, high))

    def with_changes(self, **changes) -> ContactModel:
        """A copy with some options changed (validated)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise ValueError(f"unknown ContactModel option(s) {sorted(unknown)}")
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return ContactModel(**values)


#: The paper's model: every option off (the default of every function and of EnvConfig).
PAPER_MODEL = ContactModel()


def model_parameters(model: ContactModel) -> tuple[float, ...]:
    """The options as the kernel's parameter columns (order of :data:`N_MODEL_PARAMETERS`):
    slip-velocity lateral displacement (0/1), resultant shear (0/1), skid bulldozing,
    slip-angle sinkage, full side face (0/1), skid sinkage, sin(beta) side-face scaling (0/1)."""
    return (
        float(model.lateral_displacement == "slip_velocity"),
        float(model.shear_direction == "resultant"),
        model.skid_bulldozing,
        model.slip_angle_sinkage,
        float(model.side_face == "full"),
        model.skid_sinkage,
        float(model.side_face_scaling == "sin_beta"),
    )


#: Every option on, its coefficients calibrated with the soil preset "cmu_sand_calibrated" on
#: the CMU K10 smooth wheel's trials of 0-75 deg (values to 4 digits; ``python -m
#: train.studies.single_wheel --preset`` prints them; docs/experiments/single_wheel_data.md).
CALIBRATED_CMU_MODEL = ContactModel(
    lateral_displacement="slip_velocity", shear_direction="resultant", skid_bulldozing=2.056,
    skid_sinkage=0.326, slip_angle_sinkage=0.5357, side_face="full", side_face_scaling="sin_beta",
)

#: Named contact models (``EnvConfig.contact_model`` / ``gym.make(..., contact_model=...)``
#: take a name or a ContactModel).
CONTACT_MODELS: dict[str, ContactModel] = {"paper": PAPER_MODEL,
                                           "calibrated_cmu": CALIBRATED_CMU_MODEL}


def resolve_contact_model(value) -> ContactModel:
    """A ContactModel from a ContactModel or the name of one in :data:`CONTACT_MODELS`."""
    if isinstance(value, ContactModel):
        return value
    if isinstance(value, str) and value in CONTACT_MODELS:
        return CONTACT_MODELS[value]
    raise ValueError(f"contact_model={value!r} is invalid: must be a ContactModel or one of "
                     f"{sorted(CONTACT_MODELS)}")
