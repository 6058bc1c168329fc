"""Figures 9–16 of the study (PNG, matplotlib Agg), one function per figure.

Each function takes loaded results (time series of :func:`vavlab.env.loop.evaluate`, the
``episodes.csv`` of :func:`vavlab.rl.train.train`) and writes one PNG atomically. Conventions
of the time series: index = end of each zone step, powers are averages over the record [W],
``dt_s`` the record length [s].
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from vavlab.control.hybrid import SWT_RANGE  # noqa: E402
from vavlab.env.plots import _save, _shade_occupied, first_full_week  # noqa: E402
from vavlab.env.reward import SAT_LIMITS  # noqa: E402
from vavlab.errors import InputError  # noqa: E402
from vavlab.kpi import COMFORT_BAND  # noqa: E402
from vavlab.kpi.cost import demand_15min_kw, record_prices  # noqa: E402
from vavlab.kpi.metrics import cop_30min, record_energy_kwh  # noqa: E402

#: Fixed colour per controller, so every figure reads the same way.
COLORS = {
    "a2006": "tab:red",
    "g36": "tab:orange",
    "drl": "tab:blue",
    "rules": "tab:green",
    "rules_refined": "tab:purple",
}

#: Line style per controller: the rule controllers dashed, so they stay visible over DRL.
STYLES = {"rules": "--", "rules_refined": ":"}


def _color(key: str, k: int) -> str:
    return COLORS.get(key, f"C{k}")


def zones_of(ts: pd.DataFrame) -> list[str]:
    """Zone names from the ``zat:<zone>`` columns."""
    return [c.split(":", 1)[1] for c in ts.columns if c.startswith("zat:")]


def interval_means(ts: pd.DataFrame, columns: Sequence[str], freq: str = "30min") -> pd.DataFrame:
    """Time-weighted means of ``columns`` per interval (records stamped at their end)."""
    key = (ts.index - pd.Timedelta(seconds=1)).floor(freq)
    w = ts["dt_s"].astype(float)
    num = ts[list(columns)].mul(w, axis=0).groupby(key).sum()
    return num.div(w.groupby(key).sum(), axis=0)


def hourly_energy(ts: pd.DataFrame) -> pd.DataFrame:
    """Electric energy (fan + chiller) per clock hour [kWh] as a day × hour-of-day table."""
    e = record_energy_kwh(ts)
    key = (ts.index - pd.Timedelta(seconds=1)).floor("h")
    per_hour = e.groupby(key).sum()
    table = pd.DataFrame(
        {"day": per_hour.index.strftime("%m-%d"), "hour": per_hour.index.hour, "kWh": per_hour.to_numpy()}
    )
    grid = table.pivot_table(index="day", columns="hour", values="kWh", aggfunc="sum")
    return grid.reindex(columns=range(24))


def plot_reward_components(episodes: pd.DataFrame, path: str | Path, title: str = "") -> Path:
    """Fig. 9: the reward terms (Eq. 2) summed per episode, and the total reward.

    ``episodes`` has one row per episode with ``energy_fan_kWh``, ``energy_chiller_kWh``,
    ``zat_violation``, ``sat_violation``, ``reward`` and ``kind`` (episode 0 the A2006
    warm-start episode, the last the deployment).
    """
    ep = episodes.reset_index(drop=True)
    x = ep["episode"].to_numpy()
    energy = (ep["energy_fan_kWh"] + ep["energy_chiller_kWh"]).to_numpy()
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True, height_ratios=[2, 1])
    ax = axes[0]
    ax.plot(x, ep["zat_violation"], "o-", color="tab:blue", label="comfort term: ZAT violation [K·step]")
    ax.plot(x, energy, "s-", color="tab:red", label="energy term: fan + chiller [kWh]")
    ax.plot(x, ep["sat_violation"], "^-", color="tab:green", label="SAT term: SAT violation [K²·step]")
    if (np.r_[ep["zat_violation"], energy, ep["sat_violation"]] > 0).all():
        ax.set_yscale("log")
    ax.set_ylabel("Penalty per episode (Eq. 2 term)")
    ax.set_title(title or "Fig. 9 — reward components per training episode")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    axes[1].plot(x, ep["reward"], "o-", color="black", label="total reward")
    axes[1].set_ylabel("Reward per episode [-]")
    axes[1].set_xlabel("Episode (0 = A2006 warm-start data, last = deterministic deployment)")
    axes[1].grid(alpha=0.3)
    kinds = ep["kind"].astype(str).to_numpy() if "kind" in ep else np.array([""] * len(ep))
    for a in axes:
        for xi, kind in zip(x, kinds):
            if kind == "deployment":
                a.axvspan(xi - 0.4, xi + 0.4, color="0.85", lw=0, zorder=0)
            elif kind.startswith("expert"):
                a.axvspan(xi - 0.4, xi + 0.4, color="tab:red", alpha=0.08, lw=0, zorder=0)
    axes[1].legend(fontsize=8, loc="lower right")
    axes[1].set_xticks(x)
    return _save(fig, path)


def plot_cumulative_total(
    results: Mapping[str, pd.DataFrame], labels: Mapping[str, str], path: str | Path, title: str = ""
) -> Path:
    """Fig. 12: cumulative total electric energy per controller [kWh] (fan dotted below)."""
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True, height_ratios=[2, 1])
    for k, (key, ts) in enumerate(results.items()):
        total = record_energy_kwh(ts).cumsum()
        axes[0].plot(
            ts.index,
            total,
            color=_color(key, k),
            ls=STYLES.get(key, "-"),
            lw=1.6,
            label=f"{labels.get(key, key)} ({total.iloc[-1]:.0f} kWh)",
        )
        axes[1].plot(
            ts.index,
            record_energy_kwh(ts, ["fan_power"]).cumsum(),
            color=_color(key, k),
            ls=STYLES.get(key, "-"),
            lw=1.2,
            label=labels.get(key, key),
        )
    axes[0].set_ylabel("Cumulative fan + chiller energy [kWh]")
    axes[0].set_title(title or "Fig. 12 — cumulative electric energy per controller")
    axes[0].legend(fontsize=8)
    axes[1].set_ylabel("Cumulative fan energy [kWh]")
    axes[1].set_xlabel("Time")
    axes[1].legend(fontsize=8, ncol=len(results))
    for a in axes:
        a.grid(alpha=0.3)
    fig.autofmt_xdate()
    return _save(fig, path)


def plot_hourly_heatmaps(
    results: Mapping[str, pd.DataFrame], labels: Mapping[str, str], path: str | Path, title: str = ""
) -> Path:
    """Fig. 13: hourly electric energy (fan + chiller) [kWh], day × hour of day, one panel per controller."""
    grids = {k: hourly_energy(ts) for k, ts in results.items()}
    vmax = max(float(np.nanmax(g.to_numpy())) if g.size else 0.0 for g in grids.values()) or 1.0
    n = len(grids)
    n_days = max(len(g) for g in grids.values())
    fig, axes = plt.subplots(
        1, n, figsize=(3.2 * n + 1.5, max(3.5, 0.22 * n_days + 1.8)), sharey=True, squeeze=False, layout="constrained"
    )
    im = None
    for ax, (key, g) in zip(axes[0], grids.items()):
        im = ax.imshow(g.to_numpy(), aspect="auto", cmap="viridis", vmin=0.0, vmax=vmax, interpolation="nearest")
        ax.set_title(f"{labels.get(key, key)}\n{np.nansum(g.to_numpy()):.0f} kWh", fontsize=9)
        ax.set_xticks(range(0, 24, 3), [f"{h:02d}" for h in range(0, 24, 3)])
        ax.set_xlabel("Hour of day [h]")
        ax.set_yticks(range(len(g)), g.index, fontsize=7)
    axes[0][0].set_ylabel("Day (MM-DD)")
    fig.suptitle(title or "Fig. 13 — hourly electric energy (fan + chiller) per controller")
    cbar = fig.colorbar(im, ax=axes[0].tolist(), shrink=0.9)
    cbar.set_label("Energy per hour [kWh]")
    return _save(fig, path)


def plot_week_all(
    results: Mapping[str, pd.DataFrame], labels: Mapping[str, str], path: str | Path, title: str = ""
) -> Path:
    """Fig. 14: zone temperatures (with the comfort band) and SAT over one week, per controller."""
    n = len(results)
    fig, axes = plt.subplots(
        2 * n, 1, figsize=(11, 3.6 * n), sharex=True, height_ratios=[2, 1] * n, squeeze=False, layout="constrained"
    )
    axes = axes[:, 0]
    first = next(iter(results.values()))
    t0, t1 = first_full_week(first)
    for k, (key, ts) in enumerate(results.items()):
        week = ts[(ts.index > t0) & (ts.index <= t1)]
        ax, ax_sat = axes[2 * k], axes[2 * k + 1]
        _shade_occupied([ax, ax_sat], week.index, week["occupied"].to_numpy(bool))
        ax.axhspan(*COMFORT_BAND, color="tab:green", alpha=0.18, label="comfort band 23–25 °C")
        for zone in zones_of(week):
            ax.plot(week.index, week[f"zat:{zone}"], lw=0.9, label=zone)
        ax.set_ylabel("ZAT [°C]")
        ax.set_title(f"{labels.get(key, key)}: zone air temperatures (grey = occupied) and SAT", fontsize=10)
        ax.legend(loc="upper left", ncol=6, fontsize=7)
        ax.grid(alpha=0.3)
        sat = week["supply_air_temperature"].where(week["hvac_on"].astype(bool))
        ax_sat.axhspan(*SAT_LIMITS, color="tab:orange", alpha=0.12, label="SAT limits 12–18 °C")
        ax_sat.plot(week.index, sat, color=_color(key, k), lw=0.9, label="SAT (fan on)")
        ax_sat.set_ylabel("SAT [°C]")
        ax_sat.legend(loc="upper left", ncol=2, fontsize=7)
        ax_sat.grid(alpha=0.3)
    axes[-1].set_xlabel("Time")
    fig.suptitle(title or "Fig. 14 — zone temperatures and supply air temperature over one week")
    for label in axes[-1].get_xticklabels():
        label.set_rotation(30)
        label.set_ha("right")
    return _save(fig, path)


def mean_damper_30min(ts: pd.DataFrame) -> pd.Series:
    """Mean VAV damper position over zones, averaged per 30 min with the fan on [-]."""
    cols = [c for c in ts.columns if c.startswith("vav_damper:")]
    on = ts[ts["hvac_on"].astype(bool)]
    if on.empty:
        return pd.Series(dtype=float)
    frame = pd.DataFrame({"mean": on[cols].mean(axis=1), "dt_s": on["dt_s"]}, index=on.index)
    return interval_means(frame, ["mean"])["mean"].dropna()


def plot_cop_damper_boxes(
    results: Mapping[str, pd.DataFrame], labels: Mapping[str, str], path: str | Path, title: str = ""
) -> Path:
    """Fig. 15: box plots of the 30-min chiller COP (a) and of the mean VAV damper position (b)."""
    keys = list(results)
    names = [labels.get(k, k) for k in keys]
    cops = [cop_30min(results[k]).to_numpy() for k in keys]
    dampers = [mean_damper_30min(results[k]).to_numpy() for k in keys]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8), layout="constrained")
    for ax, data, ylabel, sub in (
        (axes[0], cops, "Chiller COP, 30-min [-]", "(a) chiller COP"),
        (axes[1], dampers, "Mean VAV damper position, 30-min [-]", "(b) mean VAV damper position (5 zones, fan on)"),
    ):
        safe = [d if len(d) else np.array([np.nan]) for d in data]
        bp = ax.boxplot(safe, patch_artist=True, showfliers=True)
        for patch, key, k in zip(bp["boxes"], keys, range(len(keys))):
            patch.set_facecolor(_color(key, k))
            patch.set_alpha(0.5)
        ax.set_xticks(range(1, len(keys) + 1), names)
        ax.set_xlabel("Controller")
        ax.set_ylabel(ylabel)
        ax.set_title(sub)
        ax.grid(alpha=0.3, axis="y")
        for i, d in enumerate(data, start=1):
            if len(d):
                ax.annotate(
                    f"median {np.median(d):.2f}",
                    (i, np.median(d)),
                    xytext=(0, 6),
                    textcoords="offset points",
                    ha="center",
                    fontsize=7,
                )
    axes[1].set_ylim(0.0, 1.05)
    fig.suptitle(title or "Fig. 15 — chiller COP and mean VAV damper position per controller")
    return _save(fig, path)


def sat_flow_swt_30min(ts: pd.DataFrame) -> pd.DataFrame:
    """30-min means with the fan on: SAT [°C], supply airflow [m³/s], SWT setpoint [°C]."""
    on = ts[ts["hvac_on"].astype(bool)]
    if on.empty:
        return pd.DataFrame(columns=["supply_air_temperature", "supply_air_volume_flow", "chw_supply_setpoint"])
    cols = ["supply_air_temperature", "supply_air_volume_flow", "chw_supply_setpoint"]
    return interval_means(on, cols).dropna()


def plot_sat_flow_swt(
    results: Mapping[str, pd.DataFrame], labels: Mapping[str, str], path: str | Path, title: str = ""
) -> Path:
    """Fig. 16: SAT vs supply airflow (30-min means, fan on), coloured by the SWT setpoint, side by side."""
    data = {k: sat_flow_swt_30min(ts) for k, ts in results.items()}
    allv = pd.concat(list(data.values()))
    vmin, vmax = (
        (float(allv["chw_supply_setpoint"].min()), float(allv["chw_supply_setpoint"].max())) if len(allv) else SWT_RANGE
    )
    if vmax - vmin < 0.5:
        vmin, vmax = vmin - 0.5, vmax + 0.5
    n = len(data)
    fig, axes = plt.subplots(
        1, n, figsize=(5.5 * n + 1, 4.8), sharex=True, sharey=True, squeeze=False, layout="constrained"
    )
    sc = None
    for ax, (key, d), letter in zip(axes[0], data.items(), "abcdef"):
        sc = ax.scatter(
            d["supply_air_volume_flow"],
            d["supply_air_temperature"],
            c=d["chw_supply_setpoint"],
            cmap="coolwarm",
            vmin=vmin,
            vmax=vmax,
            s=18,
            edgecolors="none",
        )
        ax.set_title(f"({letter}) {labels.get(key, key)} ({len(d)} intervals)")
        ax.set_xlabel("Supply airflow [m³/s]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("Supply air temperature [°C]")
    cbar = fig.colorbar(sc, ax=axes[0].tolist())
    cbar.set_label("SWT setpoint [°C]")
    fig.suptitle(title or "Fig. 16 — SAT vs supply airflow coloured by SWT (30-min means, fan on)")
    return _save(fig, path)


def plot_offset_profile(
    stats: pd.DataFrame,
    labels: Mapping[str, str],
    path: str | Path,
    *,
    periods: Sequence[str] | None = None,
    offset_range: tuple[float, float] = (0.0, 1.0),
    title: str = "",
) -> Path:
    """Zone cooling-setpoint offset applied by hour of the occupied day [K], one panel per test period.

    ``stats``: :func:`vavlab.report.heldout.offset_profile_stats` (per ``row``, ``period``,
    ``hour``: ``mean``, ``min``, ``max`` over the seeds). A line per extended learned row (the
    seeds' mean, at the middle of each hour), the band from the lowest to the highest seed;
    ``offset_range``: the action's bounds [K], drawn as dotted lines.
    """
    order = list(periods) if periods is not None else list(dict.fromkeys(stats["period"]))
    order = [p for p in order if (stats["period"] == p).any()]
    fig, axes = plt.subplots(1, max(len(order), 1), figsize=(4.2 * max(len(order), 1), 3.6), sharey=True, squeeze=False)
    for a, period in zip(axes[0], order):
        for k, row in enumerate(dict.fromkeys(stats["row"])):
            s = stats[(stats["row"] == row) & (stats["period"] == period)].sort_values("hour")
            if s.empty:
                continue
            x = s["hour"].to_numpy(dtype=float) + 0.5
            n = int(s["n"].max())
            a.plot(x, s["mean"], marker="o", ms=3, color=f"C{k}", label=f"{labels.get(row, row)} ({n} seeds)")
            a.fill_between(x, s["min"], s["max"], color=f"C{k}", alpha=0.2, lw=0)
        for bound in offset_range:
            a.axhline(bound, color="0.5", ls=":", lw=1)
        a.set_title(period)
        a.set_xlabel("Hour of day (occupied)")
        a.set_xticks(range(8, 20, 2))
        a.grid(alpha=0.3)
    axes[0][0].set_ylabel("Applied zone offset [K]")
    axes[0][0].legend(fontsize=8, loc="best")
    fig.suptitle(title or "Zone cooling-setpoint offset by hour: mean over seeds, band = min–max of the seeds", y=1.04)
    return _save(fig, path)


def peak_demand_day(ts: pd.DataFrame) -> pd.Timestamp:
    """Midnight of the day holding the run's largest clock-aligned 15-min electric demand
    (:func:`vavlab.kpi.cost.demand_15min_kw`, fan + chiller): the window that sets the demand charge."""
    demand = demand_15min_kw(ts)
    if demand.empty:
        raise InputError("the time series has no recorded electric demand (no fan or chiller power records)")
    return pd.Timestamp(demand.idxmax()).normalize()


def plot_cost_day(
    runs: Mapping[str, pd.DataFrame],
    prices: pd.Series,
    day: pd.Timestamp,
    path: str | Path,
    *,
    demand_charge: float = 0.0,
    title: str = "",
) -> Path:
    """One day under a price: the price, the zone temperatures, the zone offset and the electric demand.

    Four panels over the hours of ``day`` (midnight to midnight), one line per run of ``runs``
    (label → time series of the same period):

    1. the price of each clock hour [$/kWh] (``prices``: by hour of the year, as
       :func:`vavlab.kpi.cost.hourly_prices` gives it; the first run's records);
    2. the mean zone air temperature over the zones [°C] (the band's limits dotted);
    3. the zone cooling-setpoint offset applied (``ctrl:applied_zone_offset``; 0 for a run
       without the column, such as G36) [K];
    4. the clock-aligned 15-min electric demand (fan + chiller) [kW], with each run's peak over
       its whole period dashed (the monthly demand charge is ``demand_charge`` [$/kW] times it).
    """
    start = pd.Timestamp(day).normalize()
    end = start + pd.Timedelta(days=1)
    fig, axes = plt.subplots(4, 1, figsize=(9.5, 10.5), sharex=True)
    for k, (label, ts) in enumerate(runs.items()):
        d = ts[(ts.index > start) & (ts.index <= end)]
        if d.empty:
            continue
        x = (d.index - start).total_seconds() / 3600.0
        color = f"C{k}"
        if k == 0:
            price = record_prices(d, prices)
            axes[0].step(x, price, where="post", color="0.2")
        zat = d[[c for c in d.columns if c.startswith("zat:")]].mean(axis=1)
        axes[1].plot(x, zat, color=color, label=label)
        offset = d["ctrl:applied_zone_offset"] if "ctrl:applied_zone_offset" in d.columns else pd.Series(0.0, d.index)
        axes[2].plot(x, offset.to_numpy(dtype=float), color=color, label=label)
        demand = demand_15min_kw(ts)
        peak = float(demand.max())
        dd = demand[(demand.index >= start) & (demand.index < end)]
        xd = (dd.index - start).total_seconds() / 3600.0
        axes[3].step(xd, dd.to_numpy(), where="post", color=color, label=f"{label}: period peak {peak:.2f} kW")
        axes[3].axhline(peak, color=color, ls="--", lw=1)
    for bound in COMFORT_BAND:
        axes[1].axhline(bound, color="0.5", ls=":", lw=1)
    axes[0].set_ylabel("Price [$/kWh]")
    axes[1].set_ylabel("Mean zone air [°C]")
    axes[2].set_ylabel("Zone offset [K]")
    axes[3].set_ylabel("15-min demand [kW]")
    axes[3].set_xlabel(f"Hour of {start:%m-%d}")
    axes[3].set_xticks(range(0, 25, 2))
    for a in axes:
        a.grid(alpha=0.3)
    axes[1].legend(fontsize=8, loc="best")
    axes[3].legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=1)
    charge = f", demand charge {demand_charge:g} $/kW" if demand_charge else ""
    fig.suptitle(title or f"{start:%m-%d}: price, zone temperature, offset and electric demand{charge}")
    fig.tight_layout()
    return _save(fig, path)
