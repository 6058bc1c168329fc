"""Air-cooled electric chiller, EnergyPlus ``Chiller:Electric:EIR`` model.

Model (EnergyPlus Engineering Reference, "Electric Chiller Model Based on Condenser Entering
Temperature", object ``Chiller:Electric:EIR``), with x = leaving chilled-water temperature and
y = entering condenser air temperature (outdoor dry bulb for an air-cooled chiller):

- available capacity   Q_avail = Q_ref · CAPFT(x, y)
- part-load ratio      PLR = max(0, min(Q_evap / Q_avail, PLR_max))
- cycling below PLR_min: FRAC = min(1, PLR / PLR_min)
- false loading below the minimum unloading ratio: PLR_e = max(PLR, PLR_unload)
- electric power       P = Q_avail / COP_ref · EIRFT(x, y) · EIRFPLR(PLR_e) · FRAC

with CAPFT, EIRFT biquadratic and EIRFPLR quadratic. EnergyPlus clamps each curve's inputs to
the curve's limits and its output to the curve's output limits (EnergyPlus I/O Reference,
"Group – Performance Curves": "the curve manager uses the minimum value if an independent
variable is less than the minimum, and the maximum if a variable exceeds the maximum").

Curve set (design choice, :data:`DEFAULT_CURVES`): ``ElectricEIRChiller Carrier 30RB100
336.5kW/2.8COP`` of the EnergyPlus DataSet ``AirCooledChiller.idf`` (object
``Chiller:Electric:EIR`` of that name and its curves ``... CAPFT``, ``... EIRFT``
(Curve:Biquadratic), ``... EIRFPLR`` (Curve:Quadratic)), an air-cooled scroll chiller whose
data cover leaving water 4.44–15.56 °C and entering condenser air 29.44–48.89 °C: the whole
SWT action range 4–15 °C of the study lies inside its data. Only the Carrier 30RB sets of the
file cover SWT above 10 °C, and all of them have a flat part-load curve (EIRFPLR = PLR: the
EIR does not change with load above the minimum PLR); the file has no 30RB set with a shaped
one. Its coefficients are embedded in :data:`CARRIER_30RB100` (values as in the file; the
tests check them against the shipped file). The reference capacity is rescaled to the
plant's design (chiller sizing factor × coil design duty, :func:`vavlab.hvac.sizing.size_plant`,
default factor 1.0 as EnergyPlus's ``Sizing Factor``); the reference COP, the reference
conditions (6.67 °C leaving water, 35 °C entering air: the AHRI 550/590 rating point) and the
curves are kept. At 35 °C outdoor:

==========  =======  =======  =================
SWT [°C]    CAPFT    EIRFT    COP at PLR 1
==========  =======  =======  =================
6           0.9807   1.0159   2.76
10          1.1123   0.9257   3.02
12          1.1693   0.8970   3.12
15          1.2438   0.8745   3.20
==========  =======  =======  =================

Clamp (default, ``Chiller(x_range=None)``, :data:`CLAMPED`): both curves keep the data range
of the file, as EnergyPlus does. Below 29.44 °C outdoor the 30RB curves are evaluated at
29.44 °C (no further gain in mild weather, a conservative reading); the KPI
``chiller_outside_data_share`` (:mod:`vavlab.kpi.metrics`) reports how much chiller
operation lies outside the data.

Extrapolation (explicit option, ``Chiller(x_range=X_RANGE)``;
:class:`vavlab.hvac.plant.Plant` ``chiller_clamp_to_data=False``): the leaving-water input
range of CAPFT and EIRFT is widened to take in 4–15 °C (:data:`X_RANGE`, the SWT range of the
study) and the curves are extrapolated there. With :data:`TRANE_CGAM20` (data 5.56–10 °C) this
is the plant of earlier versions.

Other curve sets (:data:`CURVE_SETS`, :func:`chiller_curve_set`): ``trane-cgam20``
(:data:`TRANE_CGAM20`, ``ElectricEIRChiller Trane CGAM20 68.9kW/2.96COP``, the default of
earlier versions, a part-load curve that is not flat), York, McQuay and Carrier 30XA sets of
the same file read from it by name, or any ``Chiller:Electric:EIR`` object name of the file.

When the load exceeds the available capacity at the SWT setpoint, the leaving water
temperature floats up until load = capacity; :class:`vavlab.hvac.plant.Plant` solves that
together with the coil.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from pathlib import Path

from vavlab.errors import ConfigError, InputError

#: Leaving chilled-water range [°C] the curves are extrapolated over with the explicit
#: extrapolation option (see docstring).
X_RANGE = (4.0, 15.0)
#: ``x_range`` value of :class:`Chiller` that keeps the data set's own limits (EnergyPlus clamp).
CLAMPED = None


@dataclass(frozen=True)
class Biquadratic:
    """EnergyPlus ``Curve:Biquadratic``: c1 + c2 x + c3 x² + c4 y + c5 y² + c6 x y, with input
    and output limits."""

    c: tuple[float, float, float, float, float, float]
    x_min: float
    x_max: float
    y_min: float
    y_max: float
    out_min: float = -math.inf
    out_max: float = math.inf

    def __call__(self, x: float, y: float) -> float:
        # conditionals rather than min/max: this runs several times per plant step
        x = self.x_min if x < self.x_min else (self.x_max if x > self.x_max else x)
        y = self.y_min if y < self.y_min else (self.y_max if y > self.y_max else y)
        c0, c1, c2, c3, c4, c5 = self.c
        v = c0 + x * (c1 + c2 * x + c5 * y) + y * (c3 + c4 * y)
        return self.out_min if v < self.out_min else (self.out_max if v > self.out_max else v)


@dataclass(frozen=True)
class Quadratic:
    """EnergyPlus ``Curve:Quadratic``: c1 + c2 x + c3 x², with input (and output) limits."""

    c: tuple[float, float, float]
    x_min: float
    x_max: float
    out_min: float = -math.inf
    out_max: float = math.inf

    def __call__(self, x: float) -> float:
        x = self.x_min if x < self.x_min else (self.x_max if x > self.x_max else x)
        c0, c1, c2 = self.c
        v = c0 + x * (c1 + c2 * x)
        return self.out_min if v < self.out_min else (self.out_max if v > self.out_max else v)


@dataclass(frozen=True)
class ChillerCurveSet:
    """A ``Chiller:Electric:EIR`` object's performance data.

    Attributes
    ----------
    name : str
    reference_capacity : float
        [W]
    reference_cop : float
        [-]
    reference_leaving_chw : float
        [°C]
    reference_entering_condenser : float
        [°C]
    capft, eirft : Biquadratic
    eirfplr : Quadratic
    min_plr, max_plr, min_unloading : float
        [-]
    """

    name: str
    reference_capacity: float
    reference_cop: float
    reference_leaving_chw: float
    reference_entering_condenser: float
    capft: Biquadratic
    eirft: Biquadratic
    eirfplr: Quadratic
    min_plr: float
    max_plr: float
    min_unloading: float


#: ``ElectricEIRChiller Trane CGAM20 68.9kW/2.96COP`` from the EnergyPlus 25.2
#: ``DataSets/AirCooledChiller.idf``, coefficients and limits as in the file.
TRANE_CGAM20 = ChillerCurveSet(
    name="ElectricEIRChiller Trane CGAM20 68.9kW/2.96COP",
    reference_capacity=68930.0,
    reference_cop=2.96,
    reference_leaving_chw=6.67,
    reference_entering_condenser=35.0,
    capft=Biquadratic(
        (1.0020652868, 0.0290829382, 0.0004981323, 0.0009088235, -0.0001680612, -0.0001752731),
        5.56,
        10.0,
        4.44,
        46.11,
        0.8316,
        1.3367,
    ),
    eirft=Biquadratic(
        (0.609429307, -0.0010745365, -0.0000580474, -0.0003768051, 0.0004576827, -0.0005942491),
        5.56,
        10.0,
        4.44,
        46.11,
        0.5449,
        1.4201,
    ),
    eirfplr=Quadratic((0.0546, 0.7604, 0.1871), 0.25, 1.0),
    min_plr=0.15,
    max_plr=1.0,
    min_unloading=0.25,
)


#: ``ElectricEIRChiller Carrier 30RB100 336.5kW/2.8COP`` from the EnergyPlus 25.2
#: ``DataSets/AirCooledChiller.idf``, coefficients and limits as in the file (the default).
CARRIER_30RB100 = ChillerCurveSet(
    name="ElectricEIRChiller Carrier 30RB100 336.5kW/2.8COP",
    reference_capacity=336500.0,
    reference_cop=2.8,
    reference_leaving_chw=6.67,
    reference_entering_condenser=35.0,
    capft=Biquadratic(
        (0.9430538117, 0.0599891917, -0.0007319592, -0.0027056331, -0.0000888424, -0.0004398433),
        4.44,
        15.56,
        29.44,
        48.89,
        0.7589,
        1.3382,
    ),
    eirft=Biquadratic(
        (0.9278916461, -0.0184792339, 0.0013666827, -0.0159731655, 0.0007055271, -0.0007407933),
        4.44,
        15.56,
        29.44,
        48.89,
        0.7554,
        1.6307,
    ),
    eirfplr=Quadratic((0.0, 1.0, 0.0), 0.15, 1.0),
    min_plr=0.1,
    max_plr=1.15,
    min_unloading=0.1,
)

#: The plant's curve set unless another is named (see module docstring).
DEFAULT_CURVES = CARRIER_30RB100

#: Curve sets by short name: ``Chiller:Electric:EIR`` object names of ``AirCooledChiller.idf``,
#: one or two per manufacturer of the file (every set rescaled to the design capacity).
CURVE_SETS: dict[str, str] = {
    "carrier-30rb100": CARRIER_30RB100.name,
    "trane-cgam20": TRANE_CGAM20.name,
    "york-ylaa0091he": "ElectricEIRChiller York YLAA0091HE 88.2kW/3.17COP",
    "mcquay-agz040d": "ElectricEIRChiller McQuay AGZ040D 133.3kW/2.96COP",
    "carrier-30xa100": "ElectricEIRChiller Carrier 30XA100 330.1kW/3.1COP",
}
#: Short name of :data:`DEFAULT_CURVES`.
DEFAULT_CHILLER = "carrier-30rb100"
#: Curve sets whose coefficients are embedded here (no DataSet file needed).
EMBEDDED_CURVES: dict[str, ChillerCurveSet] = {c.name: c for c in (CARRIER_30RB100, TRANE_CGAM20)}


def _idf_objects(text: str) -> dict[tuple[str, str], list[str]]:
    """(class, name) -> fields of every object in an IDF text (comments stripped)."""
    text = re.sub(r"!.*", "", text)
    objs = {}
    for raw in text.split(";"):
        fields = [f.strip() for f in raw.split(",")]
        if len(fields) >= 2 and fields[0]:
            objs[(fields[0].lower(), fields[1])] = fields[1:]
    return objs


def _num(s: str, default: float = math.nan) -> float:
    return float(s) if s.strip() else default


def read_chiller_from_idf(path: str | Path, name: str) -> ChillerCurveSet:
    """Parse a ``Chiller:Electric:EIR`` object and its three curves from an IDF file.

    Parameters
    ----------
    path : str or Path
        IDF file, e.g. ``vavlab.energyplus.install.datasets_dir() / "AirCooledChiller.idf"``.
    name : str
        Chiller object name.

    Returns
    -------
    ChillerCurveSet
        With the file's curve limits (no :data:`X_RANGE` widening).
    """
    objs = _idf_objects(Path(path).read_text(encoding="latin-1"))
    key = ("chiller:electric:eir", name)
    if key not in objs:
        raise InputError(f"no Chiller:Electric:EIR named {name!r} in {path}")
    f = objs[key]

    def curve(cls: str, cname: str) -> list[str]:
        if (cls, cname) not in objs:
            raise InputError(f"curve {cname!r} ({cls}) of chiller {name!r} not found in {path}")
        return objs[(cls, cname)]

    cap = curve("curve:biquadratic", f[7])
    eir = curve("curve:biquadratic", f[8])
    plr = curve("curve:quadratic", f[9])

    def biq(v: list[str]) -> Biquadratic:
        vals = [_num(s) for s in v[1:11]]
        lo = _num(v[11], -math.inf) if len(v) > 11 else -math.inf
        hi = _num(v[12], math.inf) if len(v) > 12 else math.inf
        return Biquadratic(tuple(vals[:6]), *vals[6:10], lo, hi)

    def quad(v: list[str]) -> Quadratic:
        vals = [_num(s) for s in v[1:6]]
        lo = _num(v[6], -math.inf) if len(v) > 6 else -math.inf
        hi = _num(v[7], math.inf) if len(v) > 7 else math.inf
        return Quadratic(tuple(vals[:3]), vals[3], vals[4], lo, hi)

    return ChillerCurveSet(
        name=name,
        reference_capacity=_num(f[1]),
        reference_cop=_num(f[2]),
        reference_leaving_chw=_num(f[3]),
        reference_entering_condenser=_num(f[4]),
        capft=biq(cap),
        eirft=biq(eir),
        eirfplr=quad(plr),
        min_plr=_num(f[10]),
        max_plr=_num(f[11]),
        min_unloading=_num(f[13]),
    )


def widen_chw_range(curves: ChillerCurveSet, x_range: tuple[float, float] = X_RANGE) -> ChillerCurveSet:
    """Copy of ``curves`` with the leaving-water input range of CAPFT and EIRFT widened to take
    in ``x_range`` [°C] (the union of the data range and ``x_range``: never narrower than the
    data)."""

    def wide(b: Biquadratic) -> Biquadratic:
        return replace(b, x_min=min(b.x_min, x_range[0]), x_max=max(b.x_max, x_range[1]))

    return replace(curves, capft=wide(curves.capft), eirft=wide(curves.eirft))


def dataset_file() -> Path:
    """``AirCooledChiller.idf`` of the EnergyPlus DataSets (:func:`vavlab.energyplus.install.datasets_dir`)."""
    from vavlab.energyplus.install import datasets_dir

    return datasets_dir() / "AirCooledChiller.idf"


def dataset_chiller_names(path: str | Path | None = None) -> list[str]:
    """Names of the ``Chiller:Electric:EIR`` objects of ``path`` (default :func:`dataset_file`)."""
    p = Path(path) if path is not None else dataset_file()
    objs = _idf_objects(p.read_text(encoding="latin-1"))
    return [name for cls, name in objs if cls == "chiller:electric:eir"]


def chiller_curve_set(name: str, path: str | Path | None = None) -> ChillerCurveSet:
    """The curve set of ``name``: a short name of :data:`CURVE_SETS` or a ``Chiller:Electric:EIR``
    object name of the DataSet file (``path``, default :func:`dataset_file`).

    The embedded sets (:data:`EMBEDDED_CURVES`) need no file; the others are parsed from it.

    Raises
    ------
    ConfigError
        Unknown name (the message lists the short names), or the DataSet file missing.
    """
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"chiller must be a curve set name, got {name!r}. Fix: one of {sorted(CURVE_SETS)}")
    full = CURVE_SETS.get(name.strip().lower(), name.strip())
    if full in EMBEDDED_CURVES and path is None:
        return EMBEDDED_CURVES[full]
    p = Path(path) if path is not None else dataset_file()
    if not p.is_file():
        embedded = sorted(k for k, v in CURVE_SETS.items() if v in EMBEDDED_CURVES)
        raise ConfigError(
            f"chiller {name!r} is read from the EnergyPlus DataSet {p.name}, which is not installed "
            f"({p}). Fix: use one of the embedded sets {embedded}"
        )
    if full not in dataset_chiller_names(p):
        raise ConfigError(
            f"unknown chiller {name!r}: neither a short name {sorted(CURVE_SETS)} nor a Chiller:Electric:EIR "
            f"object of {p.name}. Fix: use one of the short names, or the exact object name from that file"
        )
    return read_chiller_from_idf(p, full)


def data_limits(curves: ChillerCurveSet) -> tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) [°C] inside the input limits of both CAPFT and EIRFT:
    x = leaving chilled water, y = entering condenser air."""
    a, b = curves.capft, curves.eirft
    return (max(a.x_min, b.x_min), min(a.x_max, b.x_max), max(a.y_min, b.y_min), min(a.y_max, b.y_max))


def chiller_available_capacity(t_chw_leaving, t_condenser_in, reference_capacity, curves: ChillerCurveSet):
    """Q_avail = Q_ref · CAPFT [W].

    Parameters
    ----------
    t_chw_leaving : float
        Leaving chilled water [°C].
    t_condenser_in : float
        Entering condenser air (outdoor dry bulb) [°C].
    reference_capacity : float
        [W]
    curves : ChillerCurveSet
    """
    return reference_capacity * curves.capft(t_chw_leaving, t_condenser_in)


def chiller_power(
    load: float,
    t_chw_leaving: float,
    t_condenser_in: float,
    reference_capacity: float,
    reference_cop: float,
    curves: ChillerCurveSet,
) -> tuple[float, float, float]:
    """Electric power of a ``Chiller:Electric:EIR`` at an evaporator load.

    Parameters
    ----------
    load : float
        Evaporator load [W]; values <= 0 mean off.
    t_chw_leaving : float
        [°C]
    t_condenser_in : float
        [°C]
    reference_capacity : float
        [W]
    reference_cop : float
        [-]
    curves : ChillerCurveSet

    Returns
    -------
    (power, plr, cycling_ratio) : tuple of float
        Electric power [W], part-load ratio PLR = min(load/Q_avail, PLR_max) [-] and the
        cycling fraction FRAC [-]. A load above PLR_max · Q_avail is not met (the caller lets
        the leaving water float).
    """
    if load <= 0.0:
        return 0.0, 0.0, 0.0
    cap = reference_capacity * curves.capft(t_chw_leaving, t_condenser_in)
    plr = min(load / cap, curves.max_plr)
    frac = min(1.0, plr / curves.min_plr)
    plr_e = max(plr, curves.min_unloading)
    power = cap / reference_cop * curves.eirft(t_chw_leaving, t_condenser_in) * curves.eirfplr(plr_e) * frac
    return power, plr, frac


class Chiller:
    """Air-cooled chiller: an EIR curve set scaled to ``capacity`` [W].

    ``x_range``: None (:data:`CLAMPED`, default) keeps the curves' data range (EnergyPlus
    clamp); a range [°C] (e.g. :data:`X_RANGE`) widens the leaving-water input range of CAPFT
    and EIRFT to take it in (extrapolation, :func:`widen_chw_range`).
    """

    def __init__(
        self, capacity: float, curves: ChillerCurveSet = DEFAULT_CURVES, x_range: tuple[float, float] | None = CLAMPED
    ) -> None:
        if not capacity > 0:
            raise ConfigError(f"chiller capacity must be > 0 W, got {capacity}")
        self.capacity = float(capacity)
        #: The curve set as in its data (input limits of the fit).
        self.data = curves
        self.curves = widen_chw_range(curves, x_range) if x_range is not None else curves
        self.cop = curves.reference_cop

    @property
    def data_limits(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) [°C]: leaving chilled water x and entering condenser air y
        inside the data of both CAPFT and EIRFT (the input limits of the curve set's files)."""
        return data_limits(self.data)

    def available_capacity(self, t_chw_leaving: float, t_outdoor: float) -> float:
        """Maximum deliverable load PLR_max · Q_avail [W]."""
        return self.capacity * self.curves.capft(t_chw_leaving, t_outdoor) * self.curves.max_plr

    def power(
        self, load: float, t_chw_leaving: float, t_outdoor: float, capacity: float | None = None
    ) -> tuple[float, float, float]:
        """(power [W], PLR [-], cycling ratio [-]), see :func:`chiller_power`.

        ``capacity`` may pass Q_avail [W] = capacity · CAPFT already computed for these
        temperatures (saves a curve evaluation).
        """
        if load <= 0.0:
            return 0.0, 0.0, 0.0
        cv = self.curves
        cap = self.capacity * cv.capft(t_chw_leaving, t_outdoor) if capacity is None else capacity
        plr = min(load / cap, cv.max_plr)
        frac = min(1.0, plr / cv.min_plr)
        plr_e = max(plr, cv.min_unloading)
        power = cap / self.cop * cv.eirft(t_chw_leaving, t_outdoor) * cv.eirfplr(plr_e) * frac
        return power, plr, frac
