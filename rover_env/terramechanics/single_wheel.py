"""Measured single-wheel trials: load them, predict them with the wheel-soil model, calibrate.

The data are the CMU K10 mini-wheel trials of ``robomechanics/3d-terramechanics`` (MIT licence;
source, commit and licence in ``data/README.md``): a 58 mm rigid wheel, smooth and with 5 mm
grousers, on one sand, at slip angles 0-90 deg and slip ratios -1 to 0.9, each trial the average
force, load and sinkage of a steady run. ``train.studies.single_wheel`` scores the model on them
(``docs/experiments/single_wheel_data.md``).

Frames and signs are rover_env's (the wheel frame of :mod:`.forces`: x heading, y left, z up,
forces on the wheel from the soil): the wheel slides towards +y at the slip angle
``slip_angle_rad`` >= 0, so a side force that resists the slide is negative; a drawbar pull > 0
pushes the wheel forward; ``load_n`` > 0 is the vertical load the soil carries; ``sinkage_m`` > 0
is the depth of the rim's lowest point below the undisturbed surface.

Kinematics. The trials give the rim speed r omega and the travel speed V of the wheel centre at
the slip angle beta. The model takes the slip ratio on the heading velocity v_x = V cos beta (eq.
1) and the slip angle; at beta = 90 deg, v_x = 0 and the pair (s = 1, beta = 90 deg) no longer
says how fast the wheel spins against its slide. :func:`slip_state` takes the model's largest
slip angle (``MAX_SLIP_ANGLE_RAD``, 0.01 deg short of 90) and the slip ratio of that heading, so
that the lateral slip (1 - s) tan(beta) keeps its limit v_y / (r omega) instead of 0 x infinity.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, replace
from importlib import resources

import numpy as np

from .contact_model import OPTION_LIMITS, PAPER_MODEL, ContactModel
from .forces import MAX_SLIP_ANGLE_RAD, bisect_sinkage, contact_forces
from .soil import SOIL_BOUNDS, SoilParameters, WheelGeometry

__all__ = [
    "DATASETS",
    "SingleWheelTests",
    "Prediction",
    "Calibration",
    "load_tests",
    "slip_state",
    "predict",
    "score",
    "errors",
    "Score",
    "calibrate",
    "CMU_SAND",
    "SOIL_FIT_BOUNDS",
    "MODEL_FIT_BOUNDS",
]

_CSV = "cmu_k10_single_wheel.csv"

#: The wheels of the data set. Radius, width and grouser height are set_rover_params.m's. The
#: grouser count is not published with the data; 12 engages a grouser over the whole contact
#: arc at every measured sinkage (lambda_s = 1), i.e. the authors' shearing radius r + h_g.
DATASETS: dict[str, tuple[str, WheelGeometry]] = {
    "cmu_k10_smooth": ("smooth", WheelGeometry(radius_m=0.058, width_m=0.05)),
    "cmu_k10_grouser": ("grouser", WheelGeometry(radius_m=0.058, width_m=0.05,
                                                 grouser_height_m=0.005, grouser_count=12)),
}

#: The sand of the trials as its authors give it (terramechanics/set_soil_params.m): density
#: 1330 kg/m^3, friction angle 29 deg, cohesion 1 kPa, shear modulus 0.021 m, sinkage modulus
#: k = 8e3 kN/m^(n+2) with n0 = 1.46. Their model has one modulus k (ours: k_c / b + k_phi, so
#: k_c = 0, k_phi = k); a0, a1 and the exit angle they tune per slip angle, we take the paper's.
CMU_SAND = SoilParameters(
    cohesion_pa=1000.0, friction_angle_rad=math.radians(29.0), k_c=0.0, k_phi=8.0e6, n=1.46,
    a0=0.40, a1=0.15, k_x_m=0.021, k_y_m=0.021, density_kg_m3=1330.0,
)

_ARRAYS = ("slip_ratio", "slip_angle_rad", "load_n", "drawbar_pull_n", "side_force_n",
           "sinkage_m", "rim_speed_m_s", "travel_speed_m_s", "load_std_n", "drawbar_pull_std_n",
           "side_force_std_n", "sinkage_std_m")


@dataclass(frozen=True)
class SingleWheelTests:
    """Equal-length arrays, one entry per averaged trial, in rover_env's wheel frame (module
    docstring), and the wheel that ran them.

    Attributes:
        slip_ratio: s of eq. 1 on the heading velocity V cos(beta), in [-1, 1].
        slip_angle_rad: beta in [0, pi/2].
        load_n, drawbar_pull_n, side_force_n: measured mean forces [N].
        sinkage_m: measured mean sinkage [m].
        rim_speed_m_s, travel_speed_m_s: measured mean r omega and carriage speed V [m/s].
        *_std_*: the standard deviations of the means' samples within each trial.
        wheel: the wheel's geometry.
        name: the data set's name (``load_tests``).
        repeat: which repeat of its set point (slip angle, rim speed) each trial is: 0, 1, 2
            (splits by repeat hold out whole runs, not conditions); None when not known.
    """

    slip_ratio: np.ndarray
    slip_angle_rad: np.ndarray
    load_n: np.ndarray
    drawbar_pull_n: np.ndarray
    side_force_n: np.ndarray
    sinkage_m: np.ndarray
    rim_speed_m_s: np.ndarray
    travel_speed_m_s: np.ndarray
    load_std_n: np.ndarray
    drawbar_pull_std_n: np.ndarray
    side_force_std_n: np.ndarray
    sinkage_std_m: np.ndarray
    wheel: WheelGeometry
    name: str = ""
    repeat: np.ndarray | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.wheel, WheelGeometry):
            raise TypeError(f"wheel must be WheelGeometry, got {type(self.wheel).__name__}")
        length = None
        for name in _ARRAYS:
            value = np.asarray(getattr(self, name), dtype=float)
            if value.ndim != 1:
                raise ValueError(f"{name} must be a 1-D array, got shape {value.shape}")
            if length is None:
                length = value.shape[0]
            elif value.shape[0] != length:
                raise ValueError(f"{name} has {value.shape[0]} entries, slip_ratio {length}")
            if not np.all(np.isfinite(value)):
                bad = float(value[~np.isfinite(value)][0])
                raise ValueError(f"{name} must be finite, got {bad!r}")
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        if self.repeat is not None:
            repeat = np.asarray(self.repeat)
            if repeat.shape != (length,) or repeat.dtype.kind not in "iu":
                raise ValueError(f"repeat must be {length} ints, got {repeat.dtype} "
                                 f"{repeat.shape}")
            repeat.flags.writeable = False
            object.__setattr__(self, "repeat", repeat)
        if np.any(self.load_n <= 0.0):
            raise ValueError(f"load_n must be > 0, got {float(self.load_n.min())!r}")

    def __len__(self) -> int:
        return int(self.slip_ratio.shape[0])

    def __getitem__(self, mask) -> SingleWheelTests:
        """The trials selected by a boolean mask of length ``len(self)``, an index array or a
        slice."""
        index = np.arange(len(self))[mask] if isinstance(mask, slice) else np.asarray(mask)
        if index.size == 0 and index.dtype != bool:
            index = index.astype(int)  # an empty list selects no trial
        if index.dtype == bool:
            if index.shape != (len(self),):
                raise ValueError(f"a boolean mask must have shape ({len(self)},), got "
                                 f"{index.shape}")
        elif index.dtype.kind in "iu":
            if index.ndim != 1:
                raise ValueError(f"an index array must be 1-D, got shape {index.shape}")
            if index.size and (index.min() < -len(self) or index.max() >= len(self)):
                raise ValueError(f"index out of range for {len(self)} trials: "
                                 f"{int(index.min())}..{int(index.max())}")
        else:
            raise ValueError(f"select trials with a boolean mask or an index array, got "
                             f"dtype {index.dtype}")
        arrays = {name: getattr(self, name)[index] for name in _ARRAYS}
        return replace(self, repeat=None if self.repeat is None else self.repeat[index],
                       **arrays)

    @property
    def slip_angle_deg(self) -> np.ndarray:
        """The slip angles rounded to whole degrees (the data's set points)."""
        return np.round(np.degrees(self.slip_angle_rad)).astype(int)


def load_tests(name: str) -> SingleWheelTests:
    """The measured trials of one wheel: ``"cmu_k10_smooth"`` or ``"cmu_k10_grouser"``
    (189 trials each). ValueError for another name."""
    if name not in DATASETS:
        raise ValueError(f"name={name!r} is invalid: must be one of {sorted(DATASETS)}")
    wheel_label, wheel = DATASETS[name]
    text = resources.files("rover_env.terramechanics").joinpath("data", _CSV).read_text()
    rows = [row for row in csv.DictReader(line for line in text.splitlines()
                                          if not line.startswith("#"))
            if row["wheel"] == wheel_label]
    column = {key: np.array([float(row[key]) for row in rows]) for key in (
        "slip_angle_rad", "rim_speed_m_s", "travel_speed_m_s", "load_n", "drawbar_pull_n",
        "side_force_n", "sinkage_m", "load_std_n", "drawbar_pull_std_n", "side_force_std_n",
        "sinkage_std_m")}
    s, beta, _ = slip_state(column["rim_speed_m_s"], column["travel_speed_m_s"],
                            column["slip_angle_rad"])
    repeat = np.array([int(row["repeat"]) for row in rows])
    return SingleWheelTests(slip_ratio=s, wheel=wheel, name=name, repeat=repeat, **column)


def slip_state(rim_speed_m_s, travel_speed_m_s, slip_angle_rad):
    """``(slip_ratio, model_slip_angle_rad, lateral_slip)`` of a wheel spinning at ``r omega``
    while its centre travels at ``V`` at the slip angle beta (arrays broadcast).

    The slip angle is capped at ``MAX_SLIP_ANGLE_RAD`` (the model's own cap) and the slip ratio
    is eq. 1 on the heading velocity of that angle, V cos(beta): the lateral slip v_y / max(r
    omega, v_x) = (1 - max(s, 0)) tan(beta) then stays finite and continuous up to 90 deg (its
    limit v_y / (r omega) for a driven wheel), which eq. 1 at v_x = 0 (s = 1) would lose.
    """
    w = np.asarray(rim_speed_m_s, dtype=float)
    v = np.asarray(travel_speed_m_s, dtype=float)
    beta = np.minimum(np.asarray(slip_angle_rad, dtype=float), MAX_SLIP_ANGLE_RAD)
    v_x = v * np.cos(beta)
    v_y = v * np.sin(beta)
    speed = np.maximum(np.maximum(np.abs(w), np.abs(v_x)), 1e-12)
    s = np.clip((w - v_x) / speed, -1.0, 1.0)
    return s, beta, v_y / speed


@dataclass(frozen=True)
class Prediction:
    """The model at each trial's slip, slip angle and measured load.

    ``carried`` is False where the wheel cannot carry the load with its axle above the soil
    (sinkage < r): there the forces are the model's at sinkage r (its largest) and ``sinkage_m``
    is r, a clear outcome a fit can score instead of an exception.
    """

    drawbar_pull_n: np.ndarray
    side_force_n: np.ndarray
    sinkage_m: np.ndarray
    vertical_force_n: np.ndarray
    carried: np.ndarray


def _sinkage_for_load(soil, wheel, model, load, s, beta, iterations: int = 40):
    """Sinkage at which F_z = load (bisection on [0, r]; r where the load cannot be carried),
    and whether it was found."""
    z, capacity_n = bisect_sinkage(soil, wheel, load, s, beta, iterations, model=model)
    carried = capacity_n >= load
    return np.where(carried, z, wheel.radius_m), carried


def _check_tests(tests) -> None:
    if not isinstance(tests, SingleWheelTests):
        raise TypeError(f"tests must be SingleWheelTests, got {type(tests).__name__}")
    if len(tests) == 0:
        raise ValueError("tests holds no trials (an empty selection)")


def predict(tests: SingleWheelTests, soil: SoilParameters,
            model: ContactModel | None = None) -> Prediction:
    """The model (``model``; the paper's when None) at every trial of ``tests``: sinkage solved
    from the measured load at the trial's slip and slip angle, then the forces there."""
    _check_tests(tests)
    model = PAPER_MODEL if model is None else model
    s, beta, _ = slip_state(tests.rim_speed_m_s, tests.travel_speed_m_s, tests.slip_angle_rad)
    z, carried = _sinkage_for_load(soil, tests.wheel, model, np.asarray(tests.load_n), s, beta)
    f = contact_forces(soil, tests.wheel, z, s, beta, model=model)
    return Prediction(drawbar_pull_n=f.drawbar_pull_n, side_force_n=f.side_force_n,
                      sinkage_m=z, vertical_force_n=f.vertical_force_n, carried=carried)


@dataclass(frozen=True)
class Score:
    """Mean |predicted - measured| per trial as fractions (not newtons): the forces over the
    trial's load, the sinkage over r; :meth:`as_percent` in percent."""

    drawbar_pull: float
    side_force: float
    sinkage: float
    trials: int

    def as_percent(self) -> dict:
        return {"drawbar_pull_pct": 100 * self.drawbar_pull, "side_force_pct":
                100 * self.side_force, "sinkage_pct": 100 * self.sinkage, "trials": self.trials}


def errors(tests: SingleWheelTests, prediction: Prediction) -> dict[str, np.ndarray]:
    """Per-trial normalized errors (signed): forces / load, sinkage / wheel radius."""
    return {
        "drawbar_pull": (prediction.drawbar_pull_n - tests.drawbar_pull_n) / tests.load_n,
        "side_force": (prediction.side_force_n - tests.side_force_n) / tests.load_n,
        "sinkage": (prediction.sinkage_m - tests.sinkage_m) / tests.wheel.radius_m,
    }


def score(tests: SingleWheelTests, prediction: Prediction) -> Score:
    """The authors' score of a model (generate_paper_plots.m, model_errors), with absolute
    errors: mean over trials of |predicted - measured| / load (forces), / r (sinkage)."""
    e = errors(tests, prediction)
    return Score(*(float(np.mean(np.abs(e[k]))) for k in ("drawbar_pull", "side_force",
                                                          "sinkage")), trials=len(tests))


#: What :func:`calibrate` fits, with its bounds: (field, low, high). The bounds are published
#: ranges for dry sands, kept well inside :data:`~.soil.SOIL_BOUNDS`: friction angle 25-45 deg
#: (narrowed by :func:`calibrate` to the measured angle +- ``friction_angle_window_deg``)
#: and cohesion 0-3 kPa (Wong, Theory of Ground Vehicles, Table 2.3: dry sand 28 deg / 1.04 kPa,
#: LETE sand 31.1 deg / 1.3 kPa, sandy loams to 1.7 kPa; dense sands to 45 deg); sinkage
#: exponent 0.5-1.5 (Table 2.3's sands 0.79-1.1, the data set's authors 1.46 for this sand); the shear moduli
#: 5-40 mm (Wong Sec. 2.4: 1 cm firm, 2.5 cm loose sand; Ishigami's Table 1 14-23 mm); a0, a1
#: of the stress peak as Wong-Reece report them (a0 0.2-0.6, a1 0-0.6); the soil's stiffness as
#: the pressure it gives under a plate sunk 1 cm, 1-300 kPa (sands of Table 2.3: 10-200 kPa).
SOIL_FIT_BOUNDS: dict[str, tuple[float, float]] = {
    "cohesion_pa": (0.0, 3000.0),
    "friction_angle_rad": (math.radians(25.0), math.radians(45.0)),
    "plate_pressure_pa": (1.0e3, 3.0e5),
    "n": (0.5, 1.5),
    "n1": (0.0, 1.0),
    "a0": (0.2, 0.6),
    "a1": (0.0, 0.6),
    "k_x_m": (0.005, 0.04),
    "k_y_m": (0.005, 0.04),
    "sinkage_ratio": (0.0, 1.0),
}
#: The contact model's numeric options :func:`calibrate` fits when they are switched on.
MODEL_FIT_BOUNDS: dict[str, tuple[float, float]] = {
    name: (0.0, high) for name, high in OPTION_LIMITS.items()}
_PLATE_SINKAGE_M = 0.01


def _soil_vector(soil: SoilParameters) -> dict[str, float]:
    values = {name: getattr(soil, name) for name in SOIL_FIT_BOUNDS if name != "plate_pressure_pa"}
    values["plate_pressure_pa"] = soil.k_phi * _PLATE_SINKAGE_M ** soil.n
    return values


def _soil_from(values: dict[str, float], template: SoilParameters) -> SoilParameters:
    """A soil from fitted values: k_c = 0 (one wheel width cannot separate k_c / b from k_phi),
    k_phi from the plate pressure at 1 cm, density and the rest from ``template``."""
    # capped at SOIL_BOUNDS' k_phi (a stiff soil with a large exponent): a flat edge of the fit
    k_phi = min(values["plate_pressure_pa"] / _PLATE_SINKAGE_M ** values["n"],
                SOIL_BOUNDS["k_phi"][1])
    changes = {k: float(v) for k, v in values.items() if k != "plate_pressure_pa"}
    return replace(template, k_c=0.0, k_phi=float(k_phi), **changes)


@dataclass(frozen=True)
class Calibration:
    """The result of :func:`calibrate`: the fitted ``soil`` and contact ``model``, the fitted
    values by name, the training score and the number of trials fitted."""

    soil: SoilParameters
    model: ContactModel
    values: dict
    train_score: Score
    trials: int
    cost: float


def _residuals(tests, soil, model, sinkage_weight):
    p = predict(tests, soil, model)
    e = errors(tests, p)
    return np.concatenate((e["drawbar_pull"], e["side_force"], sinkage_weight * e["sinkage"]))


def calibrate(tests: SingleWheelTests, model: ContactModel | None = None, *,
              start: SoilParameters | None = None, sinkage_weight: float = 1.0,
              friction_angle_window_deg: float = 5.0, bounds: dict | None = None,
              max_evaluations: int = 4000) -> Calibration:
    """Fit the soil (and the contact model's switched-on numeric options) to measured trials.

    Least squares (``scipy.optimize.least_squares``, trust-region reflective with bounds, a
    soft-L1 loss so that a few trials the model cannot reach do not dominate) on the
    normalized errors of :func:`errors`: drawbar pull and side force over the load, sinkage over
    r times ``sinkage_weight``. Fitted: the fields of :data:`SOIL_FIT_BOUNDS` (published sand
    ranges) and, of :data:`MODEL_FIT_BOUNDS`, the options that are > 0 in ``model`` (their values
    are the start). Held at their measured values: the density (``start``'s) and the wheel; the
    friction angle, which a shear test measures, within ``friction_angle_window_deg`` of
    ``start``'s (the wheel data alone hardly pin it: the fit's cost is flat along it). The
    structural options of ``model`` (lateral displacement, shear direction, side face) stay as
    given. ``bounds`` replaces some of :data:`SOIL_FIT_BOUNDS` (``{"n": (0.5, 2.0)}``), e.g. to
    see where a bound holds the fit. Works on any non-empty subset of the trials; deterministic.
    """
    from scipy.optimize import least_squares

    _check_tests(tests)
    model = PAPER_MODEL if model is None else model
    if not isinstance(model, ContactModel):
        raise TypeError(f"model must be ContactModel, got {type(model).__name__}")
    start = CMU_SAND if start is None else start
    if not isinstance(start, SoilParameters):
        raise TypeError(f"start must be SoilParameters, got {type(start).__name__}")
    if not (math.isfinite(sinkage_weight) and sinkage_weight >= 0.0):
        raise ValueError(f"sinkage_weight={sinkage_weight!r} is invalid: must be finite, >= 0")
    model_free = [name for name in MODEL_FIT_BOUNDS if getattr(model, name) > 0.0]
    names = list(SOIL_FIT_BOUNDS) + model_free
    if not (math.isfinite(friction_angle_window_deg) and friction_angle_window_deg > 0.0):
        raise ValueError(f"friction_angle_window_deg={friction_angle_window_deg!r} is invalid: "
                         "must be finite, > 0")
    unknown = set(bounds or {}) - set(SOIL_FIT_BOUNDS)
    if unknown:
        raise ValueError(f"bounds={bounds!r} is invalid: unknown field(s) {sorted(unknown)}, "
                         f"must be among {list(SOIL_FIT_BOUNDS)}")
    soil_bounds = {**SOIL_FIT_BOUNDS, **(bounds or {})}
    for name, pair in soil_bounds.items():
        try:
            low, high = (float(v) for v in pair)
        except (TypeError, ValueError):
            raise ValueError(f"bounds[{name!r}]={pair!r} is invalid: must be a pair (low, "
                             "high)") from None
        if not (math.isfinite(low) and math.isfinite(high) and low < high) or (
                name == "plate_pressure_pa" and low <= 0.0):
            raise ValueError(f"bounds[{name!r}]={pair!r} is invalid: must be finite, low < high"
                             + (", low > 0" if name == "plate_pressure_pa" else ""))
        soil_bounds[name] = (low, high)
    bounds = {**soil_bounds, **MODEL_FIT_BOUNDS}
    phi_low, phi_high = soil_bounds["friction_angle_rad"]
    window = math.radians(friction_angle_window_deg)
    bounds["friction_angle_rad"] = (max(phi_low, start.friction_angle_rad - window),
                                    min(phi_high, start.friction_angle_rad + window))
    if bounds["friction_angle_rad"][0] >= bounds["friction_angle_rad"][1]:
        raise ValueError(f"start.friction_angle_rad={start.friction_angle_rad!r} is invalid: "
                         f"its window of {friction_angle_window_deg} deg lies outside "
                         f"{math.degrees(phi_low):.0f}-{math.degrees(phi_high):.0f} deg")
    initial = {**_soil_vector(start), **{k: getattr(model, k) for k in model_free}}
    log_scaled = {"plate_pressure_pa"}

    def to_x(values):
        return np.array([math.log(values[k]) if k in log_scaled else values[k] for k in names])

    def from_x(x):
        return {k: (math.exp(v) if k in log_scaled else float(v)) for k, v in zip(names, x)}

    low = to_x({k: bounds[k][0] for k in names})
    high = to_x({k: bounds[k][1] for k in names})
    x0 = np.clip(to_x(initial), low, high)

    def build(x):
        values = from_x(x)
        soil = _soil_from({k: values[k] for k in SOIL_FIT_BOUNDS}, start)
        return soil, model.with_changes(**{k: values[k] for k in model_free}), values

    def fun(x):
        soil, fitted_model, _ = build(x)
        return _residuals(tests, soil, fitted_model, sinkage_weight)

    result = least_squares(fun, x0, bounds=(low, high), loss="soft_l1", f_scale=0.1,
                           x_scale="jac", max_nfev=max_evaluations)
    soil, fitted_model, values = build(result.x)
    return Calibration(soil=soil, model=fitted_model, values=values,
                       train_score=score(tests, predict(tests, soil, fitted_model)),
                       trials=len(tests), cost=float(result.cost))
