"""The protocol's test set as cells (weather × building × period): per-cell results against G36.

A **cell** is a test period of the protocol (its name), with its own weather and building
(:class:`vavlab.spec.RunSpec`); every baseline and every learned row runs on every cell.

- :func:`cell_table` (``cells.parquet`` and ``cells.csv`` of the protocol folder): one row per
  cell, row and seed (baselines: one run, no seed) with the energy, the cost where present,
  the comfort KPIs and the change of the energy against G36 on the same cell [%];
- :func:`cell_statistics`: per row and cell the median over the seeds and the seeds within
  :data:`WITHIN_G36_PCT` of G36 at the comfort bounds;
- :func:`row_statistics`: per row the worst cell (the largest change against G36) and the
  median over the cells;
- :func:`heatmap_matrix` and :func:`plot_cell_heatmap` (``cells.png``): rows × cells coloured
  by the change against G36 (diverging, centred at 0), the values written in.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vavlab.kpi.comfort import REFERENCE_ROW, ComfortBounds

#: A seed "within G36" uses at most this much more energy than G36 on the cell [%] (and meets
#: the comfort bounds).
WITHIN_G36_PCT = 3.0
#: Columns of :func:`cell_table` (``cost_total`` NaN where a trial's KPIs lack it).
CELL_COLUMNS = (
    "cell",
    "weather",
    "building",
    "row",
    "kind",
    "seed",
    "energy_total_kWh",
    "cost_total",
    "zat_violation_degC",
    "tdis_Kh_per_zone",
    "change_vs_g36_pct",
)

#: Trial kinds of a learned row's results on a test period: its checkpoints' (``test``), its
#: extracted rules' (``rules``; the rules row has only those).
LEARNED_KINDS = ("test", "rules")

_NAN = float("nan")


def change_pct(value: float, reference: float) -> float:
    """``100 (value − reference) / reference`` [%]; NaN without a positive finite reference."""
    if not (np.isfinite(reference) and reference > 0 and np.isfinite(value)):
        return _NAN
    return 100.0 * (float(value) - float(reference)) / float(reference)


def cell_table(
    table: pd.DataFrame,
    *,
    cells: Sequence[str],
    presets: Sequence[str],
    baselines: Sequence[str],
    reference: str = REFERENCE_ROW,
) -> pd.DataFrame:
    """One row per cell, row and seed from ``table`` (``protocol.parquet``: its done ``test``
    trials of the learned rows ``presets`` (a rules row's ``rules`` trials) and the ``baseline``
    trials of ``baselines`` on the ``cells``), with ``change_vs_g36_pct`` against the
    ``reference`` baseline's energy on the same cell (NaN where it has none). Columns
    :data:`CELL_COLUMNS`; cells, then learned rows, then baselines, in the given orders."""
    done = table[table["status"] == "done"]
    rows: list[dict[str, Any]] = []
    for cell in cells:
        here = done[done["period"] == cell]
        ref = here[(here["kind"] == "baseline") & (here["row"] == reference)]
        ref_e = float(ref["energy_total_kWh"].iloc[0]) if len(ref) else _NAN
        for kind, names, trial_kinds in (("learned", presets, LEARNED_KINDS), ("baseline", baselines, ("baseline",))):
            for name in names:
                sel = here[here["kind"].isin(trial_kinds) & (here["row"] == name)].sort_values("seed")
                for rec in sel.to_dict("records"):
                    e = float(rec["energy_total_kWh"])
                    rows.append(
                        {
                            "cell": cell,
                            "weather": rec.get("weather", "default"),
                            "building": rec.get("building", "default"),
                            "row": name,
                            "kind": kind,
                            "seed": rec["seed"],
                            "energy_total_kWh": e,
                            "cost_total": float(rec.get("cost_total", _NAN)),
                            "zat_violation_degC": float(rec["zat_violation_degC"]),
                            "tdis_Kh_per_zone": float(rec["tdis_Kh_per_zone"]),
                            "change_vs_g36_pct": change_pct(e, ref_e),
                        }
                    )
    frame = pd.DataFrame(rows, columns=list(CELL_COLUMNS))
    for col in CELL_COLUMNS[6:]:
        frame[col] = frame[col].astype(float)
    frame["seed"] = frame["seed"].astype("Int64")
    return frame


def cell_statistics(
    cells: pd.DataFrame, *, comfort: ComfortBounds | None = None, within_pct: float = WITHIN_G36_PCT
) -> pd.DataFrame:
    """Per row and cell of a :func:`cell_table`: ``n`` (seeds or runs), the medians over them of
    the energy, ``zat_violation_degC``, ``tdis_Kh_per_zone`` and ``change_vs_g36_pct``, and
    ``n_within_g36``: those with a change ≤ ``within_pct`` % that meet the ``comfort`` bounds
    (default 0.5 °C·h occupied ZAT violation, 0.1 K·h/zone tdis). Rows and cells in the
    table's order."""
    bounds = comfort or ComfortBounds()
    out = []
    for (row, cell), grp in cells.groupby(["row", "cell"], sort=False):
        change = grp["change_vs_g36_pct"].to_numpy(dtype=float)
        within = [
            bool(np.isfinite(c) and c <= within_pct and bounds.met(z, t))
            for c, z, t in zip(change, grp["zat_violation_degC"], grp["tdis_Kh_per_zone"])
        ]
        out.append(
            {
                "row": row,
                "kind": grp["kind"].iloc[0],
                "cell": cell,
                "n": len(grp),
                "energy_median_kWh": _median(grp["energy_total_kWh"]),
                "zat_median": _median(grp["zat_violation_degC"]),
                "tdis_median": _median(grp["tdis_Kh_per_zone"]),
                "change_median_pct": _median(grp["change_vs_g36_pct"]),
                "n_within_g36": int(sum(within)),
            }
        )
    cols = ["row", "kind", "cell", "n", "energy_median_kWh", "zat_median", "tdis_median", "change_median_pct"]
    return pd.DataFrame(out, columns=[*cols, "n_within_g36"])


def _median(values: pd.Series) -> float:
    v = values.to_numpy(dtype=float)
    return float(np.nanmedian(v)) if np.isfinite(v).any() else _NAN


def row_statistics(per_cell: pd.DataFrame) -> pd.DataFrame:
    """Per row of a :func:`cell_statistics`: ``worst_cell`` (the cell of the largest
    ``change_median_pct``, the first of ties; "" when no cell has a change), ``worst_change_pct``,
    ``median_change_pct`` (the median over the cells) and ``n_cells`` (cells with a change)."""
    out = []
    for row, grp in per_cell.groupby("row", sort=False):
        change = grp["change_median_pct"].to_numpy(dtype=float)
        ok = np.isfinite(change)
        if ok.any():
            k = int(np.argmax(np.where(ok, change, -np.inf)))
            worst, worst_v, med = str(grp["cell"].iloc[k]), float(change[k]), float(np.median(change[ok]))
        else:
            worst, worst_v, med = "", _NAN, _NAN
        out.append(
            {
                "row": row,
                "kind": grp["kind"].iloc[0],
                "worst_cell": worst,
                "worst_change_pct": worst_v,
                "median_change_pct": med,
                "n_cells": int(ok.sum()),
            }
        )
    return pd.DataFrame(out, columns=["row", "kind", "worst_cell", "worst_change_pct", "median_change_pct", "n_cells"])


def heatmap_matrix(per_cell: pd.DataFrame, *, cells: Sequence[str], reference: str = REFERENCE_ROW) -> pd.DataFrame:
    """Rows × cells of ``change_median_pct`` (learned rows: the median over the seeds) from a
    :func:`cell_statistics`, the ``reference`` row (0 everywhere) left out; NaN where a row has no
    result on a cell. Rows in the table's order (learned first), columns ``cells``."""
    rows = [r for r in dict.fromkeys(per_cell["row"]) if r != reference]
    found = {(r, c): float(v) for r, c, v in zip(per_cell["row"], per_cell["cell"], per_cell["change_median_pct"])}
    data = [[found.get((r, c), _NAN) for c in cells] for r in rows]
    return pd.DataFrame(data, index=pd.Index(rows, name="row"), columns=pd.Index(list(cells), name="cell"), dtype=float)


def plot_cell_heatmap(matrix: pd.DataFrame, path: str | Path, *, title: str = "") -> tuple[Path, np.ndarray]:
    """Write the heat map of ``matrix`` (rows × cells, change vs G36 [%]) to ``path`` (PNG):
    a diverging colour map centred at 0 (blue: less energy than G36, red: more), each value
    written in its square ("–" without one). Returns the path and the array drawn (rows × cells)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    values = matrix.to_numpy(dtype=float)
    finite = values[np.isfinite(values)]
    span = float(np.max(np.abs(finite))) if finite.size else 1.0
    span = span if span > 0 else 1.0
    n_rows, n_cells = values.shape
    fig, ax = plt.subplots(figsize=(max(5.0, 1.5 * n_cells + 3.5), max(2.5, 0.6 * n_rows + 1.5)))
    try:
        cmap = plt.get_cmap("RdBu_r").with_extremes(bad="0.85")  # no result: grey
        norm = TwoSlopeNorm(vcenter=0.0, vmin=-span, vmax=span)
        image = ax.imshow(np.ma.masked_invalid(values), cmap=cmap, norm=norm, aspect="auto")
        for i in range(n_rows):
            for j in range(n_cells):
                v = values[i, j]
                text = "–" if not np.isfinite(v) else f"{v:+.1f}"
                dark = np.isfinite(v) and abs(v) > 0.6 * span
                ax.text(j, i, text, ha="center", va="center", fontsize=8, color="white" if dark else "black")
        # cell names "<climate>_<building>_<period>": one part a line; row labels at their "+" settings
        ax.set_xticks(range(n_cells), [str(c).replace("_", "\n") for c in matrix.columns], fontsize=7)
        ax.set_yticks(range(n_rows), [str(r).replace("+", "\n+") for r in matrix.index], fontsize=8)
        ax.set_xlabel("test cell")
        fig.colorbar(image, ax=ax, label="energy vs G36 [%]")
        if title:
            ax.set_title(title)
        shown = image.get_array()
        drawn = np.array(np.ma.getdata(shown) if shown is not None else values, dtype=float)
        from vavlab.io.results import atomic_path

        with atomic_path(Path(path)) as tmp:
            fig.savefig(tmp, dpi=120, format="png", bbox_inches="tight")
    finally:
        plt.close(fig)
    return Path(path), drawn


def cell_markdown(
    per_cell: pd.DataFrame,
    per_row: pd.DataFrame,
    *,
    cells: Sequence[str],
    where: Mapping[str, str],
    comfort: ComfortBounds,
    heatmap: str | None,
    within_pct: float = WITHIN_G36_PCT,
) -> list[str]:
    """The lines of summary.md's per-cell section: the change vs G36 per row and cell with the
    seeds within ``within_pct`` % of G36 at the comfort bounds, the median over the cells and the
    worst cell; the heat map linked (``heatmap``: its file name beside summary.md)."""
    lines = [
        "## Cells: change against G36",
        "",
        (
            "Per test cell (" + "; ".join(f"{c}: {where[c]}" for c in cells) + "), the energy change against G36 "
            f"on the same cell [%] (learned rows: the median over the seeds), and (k/n) the seeds within "
            f"+{within_pct:g} % of G36 with occupied ZAT violation ≤ {comfort.zat_max} °C·h and tdis ≤ "
            f"{comfort.tdis_max} K·h/zone; the median over the cells and the worst cell (the largest change). "
            "Every seed of every cell: cells.csv (cells.parquet)."
        ),
        "",
    ]
    header = ["controller", *cells, "median", "worst cell"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    by_key = per_cell.set_index(["row", "cell"])
    for rec in per_row.itertuples():
        if rec.row == REFERENCE_ROW:
            continue
        entries = []
        for c in cells:
            if (rec.row, c) not in by_key.index:
                entries.append("–")
                continue
            s = by_key.loc[(rec.row, c)]
            v = float(s["change_median_pct"])
            text = "–" if not np.isfinite(v) else f"{v:+.1f} %"
            entries.append(f"{text} ({int(s['n_within_g36'])}/{int(s['n'])})")
        med = "–" if not np.isfinite(rec.median_change_pct) else f"{rec.median_change_pct:+.1f} %"
        worst = "–" if not rec.worst_cell else f"{rec.worst_cell} ({rec.worst_change_pct:+.1f} %)"
        lines.append("| " + " | ".join([str(rec.row), *entries, med, worst]) + " |")
    if heatmap:
        lines += ["", f"![Energy change against G36 per row and cell]({heatmap})"]
    return lines
