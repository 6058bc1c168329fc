"""Cells (weather × building × period) and the train / validation / test cell sets of one file.

A :class:`Cell` is one episode setting: a weather file, a building and a period. Its building
is the generated small office (``None``), a :class:`SmallOfficeVariant` of it (overrides of
:class:`vavlab.building.small_office.SmallOfficeParameters`, written as an IDF into the work
folder with the small office's own writer: the same variant and weather give the same file)
or the path of an EnergyPlus model. :meth:`Cell.run_spec` turns a cell into a
:class:`vavlab.spec.RunSpec`, so every code path that runs a spec runs a cell.

A :class:`CellSet` holds three named groups, ``train``, ``validation`` and ``test``, read from
one TOML file (:meth:`CellSet.load`; ``"default"`` is :data:`DEFAULT_CELLS`)::

    buildings = "../buildings"           # folder of relative IDF paths (default: this file's)

    [variants]                           # generated small-office variants, by name
    rotated-90 = { north_axis = 90.0 }

    [[train]]                            # one entry: the product of its lists
    weather = ["chicago"]
    building = ["small-office", "rotated-90"]
    months = [5, 6, 7, 8, 9]             # one cell per month (or period = "07-01..07-14")

    [[test]]
    name = "tampa-5zone"                 # an explicit cell (an entry of one cell may be named)
    weather = "tampa"
    building = "5ZoneAirCooled.idf"
    period = "07-01..07-31"

A weather is a short name of :data:`WEATHER_FILES` (the TMY3 files shipped with EnergyPlus), a
file name in EnergyPlus's WeatherData or an EPW path; a building is ``"small-office"``, a name
of ``[variants]`` or an ``.idf`` path. Cells without a name are named
``weather/building/period`` (``chicago/rotated-90/05`` for a whole month).

The groups never overlap (:meth:`CellSet.check`): a validation or test cell with the same
climate (weather file) and the same building (the same small-office parameters, or the same
model file) as a cell of another group on days that overlap is refused. The test group is held
out further: "none seen in training or selection" is read as *a test cell's climate is in
neither the train nor the validation group, and its building neither* (a test cell of a trained
building in a new climate, or of a new building in a trained climate, is refused too), so a
test result measures a supervisor on a climate and a building it never saw. The validation
group need only not overlap the train group (selection may share a climate or a building with
training, as the default's does not).
"""

from __future__ import annotations

import hashlib
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from vavlab.building.small_office import SmallOfficeParameters, small_office_idf
from vavlab.errors import ConfigError
from vavlab.io.results import write_text_atomic
from vavlab.spec import Period, RunSpec

#: Short names of the TMY3 weather files shipped with EnergyPlus (its WeatherData folder).
WEATHER_FILES: Mapping[str, str] = {
    "chicago": "USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw",
    "san-francisco": "USA_CA_San.Francisco.Intl.AP.724940_TMY3.epw",
    "tampa": "USA_FL_Tampa.Intl.AP.722110_TMY3.epw",
    "golden": "USA_CO_Golden-NREL.724666_TMY3.epw",
    "sterling": "USA_VA_Sterling-Washington.Dulles.Intl.AP.724030_TMY3.epw",
}

#: The building name of the generated small office with its default parameters.
SMALL_OFFICE = "small-office"

#: Names of the three groups of a :class:`CellSet`.
GROUPS = ("train", "validation", "test")

_PARAMETERS = {f.name for f in fields(SmallOfficeParameters)} - {"ground_temperatures"}


@dataclass(frozen=True)
class SmallOfficeVariant:
    """The generated small office with some :class:`SmallOfficeParameters` changed.

    Attributes
    ----------
    name : str
        Name of the variant (it names its IDF file; not part of its identity).
    overrides : tuple of (str, float)
        Changed parameters, sorted by name (a mapping is accepted and sorted).

    Raises
    ------
    ConfigError
        An unknown parameter or a value outside its range (those of SmallOfficeParameters).
    """

    name: str
    overrides: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        items = dict(self.overrides)
        unknown = sorted(set(items) - _PARAMETERS)
        if unknown:
            raise ConfigError(
                f"small-office variant '{self.name}': unknown parameter(s) {', '.join(unknown)}. Fix: use "
                f"parameters of vavlab.building.small_office.SmallOfficeParameters: {', '.join(sorted(_PARAMETERS))}"
            )
        for key, value in items.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"small-office variant '{self.name}': {key} must be a number, got {value!r}")
        object.__setattr__(self, "overrides", tuple(sorted((k, float(v)) for k, v in items.items())))
        try:
            self.parameters()
        except ConfigError as exc:
            raise ConfigError(f"small-office variant '{self.name}': {exc}") from None

    def parameters(self) -> SmallOfficeParameters:
        """The small office's parameters with :attr:`overrides`."""
        return SmallOfficeParameters(**dict(self.overrides))  # type: ignore[arg-type]  # numbers only

    def write(self, folder: str | Path, epw: str | Path) -> Path:
        """Write the variant's IDF (``Site:Location`` of ``epw``) into ``folder``; its path.

        The file is named by the variant and a hash of its text, so the same variant and
        weather always give the same file and another never overwrites it.
        """
        text = small_office_idf(self.parameters(), epw=epw)
        digest = hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]
        path = Path(folder) / f"{_safe(self.name)}-{digest}.idf"
        if not (path.is_file() and path.read_text(encoding="utf-8") == text):
            write_text_atomic(path, text)
        return path


Building = SmallOfficeVariant | str | None


@dataclass(frozen=True)
class Cell:
    """One episode setting: weather × building × period.

    Attributes
    ----------
    name : str
    weather : str
        A short name of :data:`WEATHER_FILES`, a file name of EnergyPlus's WeatherData or an EPW path.
    building : SmallOfficeVariant, str or None
        None: the generated small office; a variant of it; or the path of an EnergyPlus model.
    period : Period
        First and last day (a ``"MM-DD..MM-DD"`` text or a pair is accepted).
    variant_sizing : str
        How a small-office variant's plant is sized where the run's sizing is ``"auto"``:
        ``"ach"`` (default: the small office's 4/6 ACH design, one plant and so one action space
        for every variant) or ``"loads"`` (from the variant's own design-day loads, as any other
        building; the ``g36`` action set and the ``portable`` observation are the same whatever the
        plant, so a supervisor of those trains over variants sized alike).
    """

    name: str
    weather: str
    building: Building = None
    period: Period = field(default_factory=lambda: Period("07-01", "07-31"))
    variant_sizing: str = "ach"

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ConfigError(f"a cell needs a name, got {self.name!r}")
        if not isinstance(self.weather, str) or not self.weather.strip():
            raise ConfigError(f"cell '{self.name}': weather must be a short name or an EPW path, got {self.weather!r}")
        if self.variant_sizing not in ("ach", "loads"):
            raise ConfigError(
                f"cell '{self.name}': variant_sizing must be 'ach' or 'loads', got {self.variant_sizing!r}. "
                'Fix: variant_sizing = "loads" (each variant from its own loads) or "ach" (the small office\'s)'
            )
        if isinstance(self.building, Path):
            object.__setattr__(self, "building", str(self.building))
        if self.building is not None and not isinstance(self.building, (str, SmallOfficeVariant)):
            raise ConfigError(
                f"cell '{self.name}': building must be None, a SmallOfficeVariant or an IDF path, got {self.building!r}"
            )
        if isinstance(self.building, SmallOfficeVariant) and not self.building.overrides:
            object.__setattr__(self, "building", None)  # the small office itself
        object.__setattr__(self, "period", Period.of(self.period))

    @property
    def climate(self) -> str:
        """The weather file's name (the identity of the climate in the overlap checks)."""
        return Path(WEATHER_FILES.get(self.weather, self.weather)).name

    @property
    def building_key(self) -> tuple[str, ...]:
        """The identity of the building: its small-office parameters, or its model file."""
        if self.building is None:
            return ("small-office",)
        if isinstance(self.building, SmallOfficeVariant):
            return ("small-office", *(f"{k}={v!r}" for k, v in self.building.overrides))
        return ("file", str(Path(self.building).expanduser().resolve()))

    @property
    def building_label(self) -> str:
        """Short text of the building (in names and messages)."""
        if self.building is None:
            return SMALL_OFFICE
        if isinstance(self.building, SmallOfficeVariant):
            return self.building.name
        return Path(self.building).stem

    @property
    def is_small_office(self) -> bool:
        """Whether the building is the generated small office or a variant (the same five zones)."""
        return not isinstance(self.building, str)

    def weather_path(self) -> Path:
        """The weather file, resolved.

        Raises
        ------
        ConfigError
            No such file (nor a short name, nor a file of EnergyPlus's WeatherData).
        """
        value = WEATHER_FILES.get(self.weather, self.weather)
        path = Path(value).expanduser()
        if path.is_file():
            return path.resolve()
        if len(path.parts) == 1:
            from vavlab.energyplus.install import weather_dir

            cand = weather_dir() / path.name
            if cand.is_file():
                return cand.resolve()
        raise ConfigError(
            f"cell '{self.name}': weather '{self.weather}' not found (nor in EnergyPlus's WeatherData). Fix: give "
            f"one of {', '.join(WEATHER_FILES)}, a file name of EnergyPlus's WeatherData or an EPW path"
        )

    def run_spec(self, base: RunSpec | None = None, *, work_dir: str | Path) -> RunSpec:
        """``base`` (default ``RunSpec()``) over this cell's weather, building and period.

        A variant's IDF is written into ``work_dir/buildings``. Where ``base.sizing`` is ``"auto"`` a
        variant's plant is sized by :attr:`variant_sizing`: ``"ach"``, the small office's 4/6 ACH
        rule (the variants then share the plant design and so every action set's space), or
        ``"loads"``, its own design-day loads.

        Raises
        ------
        ConfigError
            The weather or the model file does not exist.
        """
        base = base or RunSpec()
        weather = self.weather_path()
        building: str | None = None
        sizing = base.sizing
        if isinstance(self.building, SmallOfficeVariant):
            building = str(self.building.write(Path(work_dir) / "buildings", weather))
            if sizing == "auto":
                sizing = self.variant_sizing
        elif isinstance(self.building, str):
            path = Path(self.building).expanduser()
            if not path.is_file():
                raise ConfigError(
                    f"cell '{self.name}': building file '{self.building}' not found. Fix: give the folder of the "
                    "model files (CellSet.load(..., buildings=DIR), --buildings DIR; the default's test cells are "
                    "the public prototype buildings) or an existing .idf path"
                )
            building = str(path.resolve())
        return replace(
            base, weather=str(weather), building=building, start=self.period.start, end=self.period.end, sizing=sizing
        )

    def overlaps(self, other: Cell) -> bool:
        """Same climate, same building and days in common."""
        return (
            self.climate == other.climate
            and self.building_key == other.building_key
            and self.period.overlaps(other.period)
        )

    def describe(self) -> str:
        return f"'{self.name}' ({self.climate}, {self.building_label}, {self.period})"


@dataclass(frozen=True)
class CellSet:
    """The train, validation and test cells (:meth:`check`-ed on construction).

    Raises
    ------
    ConfigError
        Overlapping groups (see the module doc), two cells of one name, an empty train group.
    """

    train: tuple[Cell, ...]
    validation: tuple[Cell, ...] = ()
    test: tuple[Cell, ...] = ()
    source: str = ""

    def __post_init__(self) -> None:
        for name in GROUPS:
            object.__setattr__(self, name, tuple(getattr(self, name)))
        self.check()

    def group(self, name: str) -> tuple[Cell, ...]:
        """The cells of group ``name`` (one of :data:`GROUPS`)."""
        if name not in GROUPS:
            raise ConfigError(f"unknown cell group '{name}'. Fix: one of {', '.join(GROUPS)}")
        return getattr(self, name)

    def check(self) -> None:
        """Refuse overlapping groups (module doc)."""
        where = f" in {self.source}" if self.source else ""
        if not self.train:
            raise ConfigError(f"the cell set{where} has no train cells. Fix: add a [[train]] entry")
        seen: dict[str, str] = {}
        for group in GROUPS:
            for cell in getattr(self, group):
                if cell.name in seen:
                    raise ConfigError(
                        f"cell name '{cell.name}' is used twice{where} ({seen[cell.name]} and {group}). Fix: give "
                        "each cell its own name"
                    )
                seen[cell.name] = group
        pairs = (("validation", "train"), ("test", "train"), ("test", "validation"))
        for held, other in pairs:
            for a in getattr(self, held):
                for b in getattr(self, other):
                    if a.overlaps(b):
                        raise ConfigError(
                            f"{held} cell {a.describe()} overlaps {other} cell {b.describe()}{where}: the same "
                            f"climate and building on common days. Fix: change the {held} cell's weather, building "
                            "or period, or remove one of the two"
                        )
        seen_climates = {c.climate: c for c in self.train + self.validation}
        seen_buildings = {c.building_key: c for c in self.train + self.validation}
        for cell in self.test:
            if cell.climate in seen_climates:
                b = seen_climates[cell.climate]
                raise ConfigError(
                    f"test cell {cell.describe()} has the climate of {_group_of(self, b)} cell {b.describe()}{where}: "
                    "a test cell's climate must be in neither the train nor the validation group. Fix: give the "
                    "test cell another weather, or move the other cell's climate out of train/validation"
                )
            if cell.building_key in seen_buildings:
                b = seen_buildings[cell.building_key]
                raise ConfigError(
                    f"test cell {cell.describe()} has the building of {_group_of(self, b)} cell {b.describe()}"
                    f"{where}: a test cell's building must be in neither the train nor the validation group. Fix: "
                    "give the test cell another building, or move that building out of train/validation"
                )

    @classmethod
    def load(cls, source: str | Path, *, buildings: str | Path | None = None) -> CellSet:
        """Read a cell set: a TOML file (module doc) or ``"default"`` (:data:`DEFAULT_CELLS`).

        ``buildings`` is the folder of relative model paths (default: the file's ``buildings``
        key, relative to the file, else the file's folder; for ``"default"``: the current folder).

        Raises
        ------
        ConfigError
            No such file, TOML errors, unknown keys, bad values, overlapping groups.
        """
        if str(source) == "default":
            return cls.parse(DEFAULT_CELLS, source="the default cell set", base_dir=Path("."), buildings=buildings)
        path = Path(source).expanduser()
        if not path.is_file():
            raise ConfigError(f"cell set file '{source}' not found. Fix: give a TOML file of cells, or 'default'")
        return cls.parse(path.read_text(encoding="utf-8"), source=str(path), base_dir=path.parent, buildings=buildings)

    @classmethod
    def parse(
        cls, text: str, *, source: str = "", base_dir: str | Path = ".", buildings: str | Path | None = None
    ) -> CellSet:
        """A cell set from TOML ``text`` (see :meth:`load`)."""
        what = source or "the cell set"
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(
                f"{what} is not valid TOML: {exc}. Fix: see docs/usage.md 'Training over cells'"
            ) from None
        unknown = sorted(set(data) - {"buildings", "variants", "variant_sizing", *GROUPS})
        if unknown:
            raise ConfigError(
                f"{what}: unknown key(s) {', '.join(unknown)}. Fix: use buildings, variants, variant_sizing, train, "
                "validation, test"
            )
        root = Path(buildings) if buildings is not None else Path(base_dir) / str(data.get("buildings", "."))
        variants = _variants(data.get("variants", {}), what)
        sizing = str(data.get("variant_sizing", "ach"))
        groups = {
            g: tuple(replace(c, variant_sizing=sizing) for c in _expand(data.get(g, []), g, variants, root, what))
            for g in GROUPS
        }
        return cls(groups["train"], groups["validation"], groups["test"], source=what)

    def table(self) -> list[dict[str, str]]:
        """One row per cell: group, name, climate, building, period."""
        return [
            {"group": g, "name": c.name, "climate": c.climate, "building": c.building_label, "period": str(c.period)}
            for g in GROUPS
            for c in getattr(self, g)
        ]


def _group_of(cells: CellSet, cell: Cell) -> str:
    return "train" if cell in cells.train else "validation"


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)


def _variants(raw: Any, what: str) -> dict[str, SmallOfficeVariant]:
    if not isinstance(raw, dict):
        raise ConfigError(f"{what}: [variants] must be a table of name = {{ parameter = value }}")
    out = {}
    for name, overrides in raw.items():
        if name == SMALL_OFFICE:
            raise ConfigError(
                f"{what}: '{SMALL_OFFICE}' is the unchanged small office. Fix: name the variant otherwise"
            )
        if not isinstance(overrides, dict):
            raise ConfigError(f"{what}: variant '{name}' must be a table of parameter = value")
        out[name] = SmallOfficeVariant(name, tuple(overrides.items()))
    return out


def _as_list(value: Any, key: str, where: str) -> list[Any]:
    items = value if isinstance(value, list) else [value]
    if not items:
        raise ConfigError(f"{where}: '{key}' is empty. Fix: give at least one value")
    return items


_ENTRY_KEYS = {"name", "weather", "building", "months", "period", "periods"}


def _expand(
    entries: Any, group: str, variants: Mapping[str, SmallOfficeVariant], root: Path, what: str
) -> Iterable[Cell]:
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise ConfigError(f"{what}: '{group}' must be a list of tables ([[{group}]] entries)")
    for k, entry in enumerate(entries):
        where = f"{what}, [[{group}]] entry {k + 1}"
        unknown = sorted(set(entry) - _ENTRY_KEYS)
        if unknown:
            raise ConfigError(
                f"{where}: unknown key(s) {', '.join(unknown)}. Fix: use {', '.join(sorted(_ENTRY_KEYS))}"
            )
        if "weather" not in entry:
            raise ConfigError(f"{where}: no 'weather'. Fix: e.g. weather = \"chicago\"")
        weathers = [str(w) for w in _as_list(entry["weather"], "weather", where)]
        raw_builds = _as_list(entry.get("building", SMALL_OFFICE), "building", where)
        builds = [_building(b, variants, root, where) for b in raw_builds]
        periods = _periods(entry, where)
        product = [(w, b, p) for w in weathers for b in builds for p in periods]
        if "name" in entry and len(product) != 1:
            raise ConfigError(
                f"{where}: 'name' names one cell, but the entry gives {len(product)}. Fix: leave out the name "
                "(cells are then named weather/building/period) or give one weather, building and period"
            )
        for w, (b, label), (p, plabel) in product:
            name = str(entry["name"]) if "name" in entry else f"{Path(w).stem}/{label}/{plabel}"
            yield Cell(name, w, b, p)


def _building(value: Any, variants: Mapping[str, SmallOfficeVariant], root: Path, where: str) -> tuple[Building, str]:
    text = str(value)
    if text == SMALL_OFFICE:
        return None, SMALL_OFFICE
    if text in variants:
        return variants[text], text
    if text.lower().endswith(".idf"):
        path = Path(text).expanduser()
        return str(path if path.is_absolute() else root / path), path.stem
    raise ConfigError(
        f"{where}: building '{text}' is neither '{SMALL_OFFICE}', a variant ({', '.join(variants) or 'none defined'}) "
        "nor an .idf path. Fix: define it under [variants] or give the model file"
    )


_MONTH_END = (31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31)


def _periods(entry: Mapping[str, Any], where: str) -> list[tuple[Period, str]]:
    given = [k for k in ("months", "period", "periods") if k in entry]
    if len(given) != 1:
        raise ConfigError(
            f"{where}: give exactly one of months, period, periods (got {', '.join(given) or 'none'}). Fix: e.g. "
            'months = [5, 6, 7, 8, 9] or period = "07-01..07-31"'
        )
    key = given[0]
    out = []
    for value in _as_list(entry[key], key, where):
        if key == "months":
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 12:
                raise ConfigError(f"{where}: months must be whole numbers 1-12, got {value!r}")
            out.append((Period(f"{value:02d}-01", f"{value:02d}-{_MONTH_END[value - 1]:02d}"), f"{value:02d}"))
        else:
            try:
                p = Period.parse(str(value))
            except ConfigError as exc:
                raise ConfigError(f"{where}: {exc}") from None
            out.append((p, str(p)))
    return out


def check_cells(cells: Sequence[Cell]) -> tuple[Cell, ...]:
    """``cells`` as a tuple; refuses an empty sequence and anything that is not a Cell."""
    out = tuple(cells)
    if not out or not all(isinstance(c, Cell) for c in out):
        raise ConfigError("give at least one vavlab.env.cells.Cell (e.g. CellSet.load('default').train)")
    return out


#: The default cell set (``CellSet.load("default")``, docs/usage.md "Training over cells").
#: Train: Chicago O'Hare × four small-office variants × May–September, 20 one-month cells.
#: Validation: Sterling VA (a climate not in train) × a variant not in train, June and August.
#: Test: San Francisco, Tampa, Golden CO × three public prototype buildings, July; their files
#: are named relative to the ``buildings`` folder given to :meth:`CellSet.load`.
DEFAULT_CELLS = """
# the variants' plants sized from their own design-day loads, as an engineer would size them (the
# small office's 4/6 ACH plant left the glazed and high-gain variants outside the comfort band
# under G36); the portable recipe's g36 actions and portable observation are the same whatever
# the plant
variant_sizing = "loads"

[variants]
rotated-90 = { north_axis = 90.0 }
light-envelope = { wall_u = 1.5, roof_u = 0.5, window_u = 4.5 }
high-gains = { lighting_power_density = 16.0, plug_power_density = 16.0 }
glazed = { window_to_wall_ratio = 0.35, window_shgc = 0.5 }

[[train]]
weather = "chicago"
building = ["small-office", "rotated-90", "light-envelope", "high-gains"]
months = [5, 6, 7, 8, 9]

[[validation]]
weather = "sterling"
building = "glazed"
months = [8]

[[test]]
weather = ["san-francisco", "tampa", "golden"]
building = ["5ZoneAirCooled.idf", "RefBldgMediumOfficeNew2004_Chicago.idf", "ASHRAE901_OfficeMedium_STD2019_Denver.idf"]
months = [7]
"""
