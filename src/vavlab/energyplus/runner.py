"""Run a whole EnergyPlus model through the C API, without callbacks."""

from __future__ import annotations

from os import PathLike
from pathlib import Path

from vavlab.energyplus.api import State
from vavlab.energyplus.errors import EnergyPlusRunError, check_input_file


def energyplus_args(idf: Path, epw: Path, out_dir: Path) -> list[str]:
    """Command-line arguments of one run: ``-w EPW -d OUT IDF``."""
    return ["-w", str(epw), "-d", str(out_dir), str(idf)]


def prepare_run(
    idf: str | PathLike[str], epw: str | PathLike[str], out_dir: str | PathLike[str]
) -> tuple[Path, Path, Path]:
    """Check the input files and create the output folder.

    Returns
    -------
    (idf, epw, out_dir) : tuple of Path
        Absolute paths.

    Raises
    ------
    MissingInputFileError
        When the IDF or the EPW file does not exist.
    """
    idf_p = check_input_file("IDF", idf, "pass the path of an existing EnergyPlus 25.2 input file (.idf)")
    epw_p = check_input_file(
        "EPW weather",
        epw,
        "pass an existing .epw file, e.g. vavlab.energyplus.install.default_weather_path()",
    )
    out_p = Path(out_dir).expanduser().resolve()
    out_p.mkdir(parents=True, exist_ok=True)
    return idf_p, epw_p, out_p


def run_energyplus(
    idf: str | PathLike[str],
    epw: str | PathLike[str],
    out_dir: str | PathLike[str],
    *,
    quiet: bool = True,
) -> Path:
    """Simulate a model with EnergyPlus (in this process, through the C API).

    Parameters
    ----------
    idf : path
        EnergyPlus 25.2 input file.
    epw : path
        Weather file.
    out_dir : path
        Output folder (created); EnergyPlus writes ``eplusout.*`` there.
    quiet : bool
        Suppress EnergyPlus's console output.

    Returns
    -------
    Path
        ``out_dir``, absolute.

    Raises
    ------
    MissingInputFileError
        When ``idf`` or ``epw`` does not exist.
    EnergyPlusRunError
        When EnergyPlus exits with a non-zero code; quotes ``eplusout.err``.
    """
    idf_p, epw_p, out_p = prepare_run(idf, epw, out_dir)
    state = State()
    try:
        state.set_console_output(not quiet)
        code = state.run(energyplus_args(idf_p, epw_p, out_p))
    finally:
        state.delete()
    if code != 0:
        raise EnergyPlusRunError(code, out_p / "eplusout.err", f"running {idf_p.name}")
    return out_p
