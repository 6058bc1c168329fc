"""Shared helpers of the building tests."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

from vavlab.energyplus.install import binary_path, default_weather_path

#: <repo>/../shared (reference data; absent in CI-only checkouts).
SHARED = Path(__file__).resolve().parents[3] / "shared"
REFERENCE_IDF = SHARED / "reference" / "RefBldgSmallOfficeNew2004_Chicago.idf"


@pytest.fixture
def reference_idf() -> Path:
    if not REFERENCE_IDF.is_file():
        pytest.skip(f"reference model {REFERENCE_IDF} not available")
    return REFERENCE_IDF


def run_plain_energyplus(idf: Path, out_dir: Path) -> tuple[int, str]:
    """Run the plain ``energyplus`` program; return its exit code and ``eplusout.err``."""
    proc = subprocess.run(
        [str(binary_path()), "-w", str(default_weather_path()), "-d", str(out_dir), str(idf)],
        capture_output=True, text=True, timeout=300,
    )
    err = out_dir / "eplusout.err"
    return proc.returncode, err.read_text() if err.exists() else proc.stdout + proc.stderr


def polygon_area(points: np.ndarray) -> float:
    """Area of a planar 3-D polygon (Newell's method, the 3-D shoelace formula) [m²]."""
    return 0.5 * float(np.linalg.norm(polygon_normal(points)))


def polygon_normal(points: np.ndarray) -> np.ndarray:
    """Newell normal of a polygon, length 2 × area, direction by the right-hand rule."""
    p = np.asarray(points, dtype=float)
    return np.cross(p, np.roll(p, -1, axis=0)).sum(axis=0)


def surface_vertices(fields: list[str], first: int) -> np.ndarray:
    """Vertices of a surface object whose vertex count is at field ``first``."""
    n = int(fields[first])
    values = [float(v) for v in fields[first + 1:first + 1 + 3 * n]]
    return np.array(values).reshape(n, 3)
