"""The report's discussion, written from the computed numbers (no conclusion is fixed in advance).

:func:`discuss` compares the simulated KPIs with the paper's (Tables 4–6): the ordering of
the controllers, the savings in %, the fan/chiller split, comfort, the rule set, and the
reasons the absolute numbers differ. Every number it states is also returned in
``Discussion.numbers`` so that tests can check the text against the data.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from vavlab.report.paper import PAPER_DEPLOYMENT_S, PAPER_KPIS, PAPER_RULE_COUNTS, PAPER_TRAINING_S, PAPER_TREE_METRICS
from vavlab.report.tables import LABELS

#: The paper's energy ordering, lowest first (§4.3).
PAPER_ORDER = ("drl", "rules", "g36", "a2006")

#: Turin's July monthly mean outdoor temperature as given in the project spec §3 [°C].
TURIN_JULY_MEAN_C = 23.0


def pct_saving(reference: float, value: float) -> float:
    """Saving of ``value`` relative to ``reference`` [%] (positive = less energy)."""
    return 100.0 * (reference - value) / reference if reference else math.nan


def _label(key: str) -> str:
    return LABELS.get(key, key)


def _order_text(keys: Sequence[str]) -> str:
    return " < ".join(_label(k) for k in keys)


@dataclass
class Discussion:
    """Paragraphs of the discussion and the numbers they state."""

    paragraphs: list[str]
    numbers: dict[str, Any] = field(default_factory=dict)
    #: The "what holds" bullets of the report's one-screen summary (each finding stated once:
    #: the paragraphs do not repeat them).
    summary: list[str] = field(default_factory=list)

    def markdown(self) -> str:
        return "\n\n".join(self.paragraphs) + "\n"


def _inversions(order: Sequence[str]) -> list[tuple[str, str]]:
    """Pairs (a, b) the paper has a < b in energy but the simulation has b < a (or equal)."""
    pos = {k: i for i, k in enumerate(order)}
    out = []
    ref = [k for k in PAPER_ORDER if k in pos]
    for i, a in enumerate(ref):
        for b in ref[i + 1 :]:
            if pos[a] > pos[b]:
                out.append((a, b))
    return out


def _ordering(energy: dict[str, float], num: dict[str, Any], ctx: Mapping[str, Any]) -> str | None:
    """The paper's energy ordering DRL < RE < G36 < A2006, and whether it holds (totals: the summary table)."""
    four = [k for k in PAPER_ORDER if k in energy]
    order = sorted(four, key=lambda k: energy[k])
    num["order"] = order
    inv = _inversions(order)
    num["paper_order_holds"] = not inv and len(four) == len(PAPER_ORDER)
    if num["paper_order_holds"]:
        return (
            f"**Ordering.** By total electric energy (fan + chiller; the summary table): {_order_text(order)}. "
            f"The paper's ordering {_order_text(PAPER_ORDER)} holds in this simulation."
        )

    def cmp(a: str, b: str) -> str:
        return "more than" if energy[a] > energy[b] else "as much as"

    swapped = "; ".join(
        f"{_label(a)} uses {energy[a]:.1f} kWh, {cmp(a, b)} {_label(b)} ({energy[b]:.1f} kWh)" for a, b in inv
    )
    return (
        f"**Ordering.** By total electric energy (fan + chiller; the summary table): {_order_text(order)}. "
        f"The paper's ordering {_order_text(PAPER_ORDER)} does not hold here"
        + (f": {swapped}." if swapped else " (not all four controllers were simulated).")
    )


def _savings(energy: dict[str, float], num: dict[str, Any], ctx: Mapping[str, Any]) -> str | None:
    """Savings against the baselines and against the paper's.

    Every saving is recorded in ``num``; the paragraph states those the summary does not
    (:func:`_summary` states G36 vs A2006, DRL vs both baselines and RE vs DRL): the rules'
    savings against the baselines and the refined rules against the one-shot ones.
    """
    lines = []
    for who in ("drl", "rules", "rules_refined"):
        for ref in ("a2006", "g36"):
            if who in energy and ref in energy:
                s = pct_saving(energy[ref], energy[who])
                num[f"saving_{who}_vs_{ref}_pct"] = s
                p = (
                    pct_saving(PAPER_KPIS[ref]["energy_total_kWh"], PAPER_KPIS[who]["energy_total_kWh"])
                    if who in PAPER_KPIS
                    else math.nan
                )
                num[f"paper_saving_{who}_vs_{ref}_pct"] = p
                if who != "drl":
                    word = "less" if s >= 0 else "more"
                    ptxt = f" (paper: {p:.1f} % less)" if math.isfinite(p) else ""
                    lines.append(f"{_label(who)} used {abs(s):.1f} % {word} energy than {_label(ref)}{ptxt}")
    if "g36" in energy and "a2006" in energy:
        num["saving_g36_vs_a2006_pct"] = pct_saving(energy["a2006"], energy["g36"])
        num["paper_saving_g36_vs_a2006_pct"] = pct_saving(
            PAPER_KPIS["a2006"]["energy_total_kWh"], PAPER_KPIS["g36"]["energy_total_kWh"]
        )
    if "saving_drl_vs_a2006_pct" in num and "saving_drl_vs_g36_pct" in num:
        lo = min(num["saving_drl_vs_a2006_pct"], num["saving_drl_vs_g36_pct"])
        hi = max(num["saving_drl_vs_a2006_pct"], num["saving_drl_vs_g36_pct"])
        num["drl_saving_in_paper_range"] = 17.0 <= lo and hi <= 21.5
    if "rules" in energy and "drl" in energy:
        num["re_vs_drl_pct"] = 100.0 * (energy["rules"] - energy["drl"]) / energy["drl"]
        num["paper_re_vs_drl_pct"] = (
            100.0
            * (PAPER_KPIS["rules"]["energy_total_kWh"] - PAPER_KPIS["drl"]["energy_total_kWh"])
            / PAPER_KPIS["drl"]["energy_total_kWh"]
        )
        num["re_within_3pct_of_drl"] = abs(num["re_vs_drl_pct"]) <= 3.5
    text = "**Savings.** " + "; ".join(lines) + "." if lines else ""
    if "rules_refined" in energy and "rules" in energy:
        d = pct_saving(energy["rules"], energy["rules_refined"])
        num["saving_rules_refined_vs_rules_pct"] = d
        change = "the same energy as" if abs(d) < 0.05 else f"{abs(d):.1f} % {'less' if d >= 0 else 'more'} energy than"
        text += (
            f" The closed-loop refined rules (DAgger, iteration {ctx.get('refined_iteration', '?')} kept) use "
            f"{change} the one-shot rules"
            + (
                f" and are {100.0 * (energy['rules_refined'] - energy['drl']) / energy['drl']:+.1f} % from DRL."
                if "drl" in energy
                else "."
            )
        )
    return text.strip() or None


def _range(values: Sequence[float], unit: str, digits: int = 1) -> tuple[str, dict[str, float]]:
    """'X unit (range a to b[; 95 % CI of the median c to d])' of ``values`` (X: the median) and the numbers."""
    from vavlab.kpi.spread import spread

    st = spread(values)
    text = f"{st['median']:.{digits}f} {unit} (range {st['min']:.{digits}f} to {st['max']:.{digits}f}"
    if math.isfinite(st["ci_low"]):
        text += f"; 95 % CI of the median {st['ci_low']:.{digits}f} to {st['ci_high']:.{digits}f}"
    return text + ")", st


def _seeds(energy: dict[str, float], num: dict[str, Any], ctx: Mapping[str, Any]) -> str | None:
    """Several training seeds: the median of each learned controller with its spread, not the best run."""
    n = int(ctx.get("n_seeds") or 0)
    if n < 2:
        return None
    num["n_seeds"] = n
    parts = []
    for who, by_seed in ctx.get("seed_energy", {}).items():
        vals = [float(v) for v in by_seed.values()]
        e_txt, e_st = _range(vals, "kWh")
        num[f"{who}_energy_spread"] = e_st
        zat = [float(v) for v in ctx.get("seed_zat", {}).get(who, {}).values()]
        z_txt, z_st = _range(zat, "°C·h", 2)
        num[f"{who}_zat_spread"] = z_st
        bit = f"{_label(who)} median {e_txt}, ZAT violation median {z_txt}"
        if "a2006" in energy:
            s_txt, s_st = _range([pct_saving(energy["a2006"], v) for v in vals], "%")
            num[f"saving_{who}_vs_a2006_spread"] = s_st
            bit += f", saving against A2006 median {s_txt}"
        parts.append(bit)
    seeds = ", ".join(map(str, ctx.get("seeds", [])))
    return (
        f"**Seeds.** The learned controllers over the {n} training seeds ({seeds}), median and spread: "
        + "; ".join(parts)
        + "."
    )


def _fan_chiller(kpis: Mapping[str, Mapping[str, float]], num: dict[str, Any]) -> str | None:
    """Where DRL saves against A2006: fan and chiller, COP and damper positions."""
    if "drl" in kpis and "a2006" in kpis:
        fan_s = float(kpis["a2006"]["energy_fan_kWh"]) - float(kpis["drl"]["energy_fan_kWh"])
        ch_s = float(kpis["a2006"]["energy_chiller_kWh"]) - float(kpis["drl"]["energy_chiller_kWh"])
        num["drl_fan_saving_kWh"], num["drl_chiller_saving_kWh"] = fan_s, ch_s
        num["drl_fan_saving_pct"] = pct_saving(
            float(kpis["a2006"]["energy_fan_kWh"]), float(kpis["drl"]["energy_fan_kWh"])
        )
        num["drl_chiller_saving_pct"] = pct_saving(
            float(kpis["a2006"]["energy_chiller_kWh"]), float(kpis["drl"]["energy_chiller_kWh"])
        )
        p_fan = pct_saving(213.0, 71.0)
        p_ch = pct_saving(966.0, 867.0)
        cop_a = kpis["a2006"].get("chiller_cop_median", math.nan)
        cop_d = kpis["drl"].get("chiller_cop_median", math.nan)
        dmp_a, dmp_d = kpis["a2006"].get("mean_vav_damper", math.nan), kpis["drl"].get("mean_vav_damper", math.nan)
        num["cop_median_a2006"], num["cop_median_drl"] = cop_a, cop_d
        return (
            f"**Fan and chiller.** Against A2006, DRL changed fan energy by {-num['drl_fan_saving_pct']:+.1f} % "
            f"({-fan_s:+.1f} kWh; paper −{p_fan:.1f} %) and chiller energy by "
            f"{-num['drl_chiller_saving_pct']:+.1f} % "
            f"({-ch_s:+.1f} kWh; paper −{p_ch:.1f} %). The median 30-min chiller COP is {cop_d:.2f} with DRL and "
            f"{cop_a:.2f} with A2006 (paper: DRL has the highest median COP — "
            f"{'the same here' if cop_d >= cop_a else 'not the case here'}); the mean VAV damper position is "
            f"{dmp_d:.2f} vs {dmp_a:.2f} (paper: DRL keeps the dampers more open than A2006 — "
            f"{'the same here' if dmp_d > dmp_a else 'not the case here'})."
        )
    return None


def _comfort(kpis: Mapping[str, Mapping[str, float]], num: dict[str, Any]) -> str | None:
    """Whether the learned controllers keep comfort better than the baselines (values: Table 6).

    The DRL's claim is the summary's (:func:`_summary`); the paragraph states the rules' and
    what the two ZAT-violation columns compare.
    """
    viol = {k: float(v["zat_violation_degC"]) for k, v in kpis.items()}
    if not viol:
        return None
    num["zat_violation"] = viol
    base = [viol[k] for k in ("a2006", "g36") if k in viol]
    claims = []
    for who in ("drl", "rules", "rules_refined"):
        if who in viol and base:
            fewer = viol[who] < min(base)
            num[f"{who}_fewer_violations_than_baselines"] = fewer
            if who != "drl":
                claims.append(
                    f"{_label(who)} {'has' if fewer else 'does not have'} fewer violations than both baselines"
                    + (" (paper: RE has)" if who == "rules" else "")
                )
    return (
        "**Comfort.** "
        + ("; ".join(claims) + ". " if claims else "")
        + "The paper does not define its ZAT-violation integral; vavlab sums the distance of each "
        "zone's hourly mean temperature outside 23–25 °C over occupied hours, so vavlab's and the paper's "
        "columns of Table 6 compare in ranking rather than in magnitude (tdis is the BOPTEST definition)."
    )


def _rules(tree_table: pd.DataFrame | None, num: dict[str, Any], ctx: Mapping[str, Any]) -> str | None:
    """Tree accuracy and rule counts against the paper's; rules that never fired."""
    if tree_table is not None and len(tree_table):
        t = tree_table.set_index("key")
        bits = []
        for a in ("swt", "damper", "valve"):
            if a in t.index:
                num[f"tree_{a}_mae"] = float(t.loc[a, "MAE"])
                num[f"tree_{a}_rules"] = int(t.loc[a, "rules"])
                n_r = int(t.loc[a, "rules"])
                bits.append(
                    f"{a.upper() if a == 'swt' else a} MAE {t.loc[a, 'MAE']:.3f} with "
                    f"{n_r} rule{'s' if n_r != 1 else ''} "
                    f"(paper {PAPER_TREE_METRICS[a]['mae']:.3f}, {PAPER_RULE_COUNTS[a]} rules)"
                )
        text = "**Rules.** Tree accuracy on the DRL deployment data: " + "; ".join(bits) + "."
        never = ctx.get("never_fired")
        if isinstance(never, Mapping):
            n_never = sum(len(v) for v in never.values())
            num["n_rules_never_fired"] = n_never
            detail = ", ".join(f"{a}: {', '.join(map(str, v))}" for a, v in never.items() if v) or "none"
            text += (
                f" In the RE deployment {n_never} rule(s) never fired ({detail}); the paper reports one "
                "(SWT rule 7) — the trees are fitted on the DRL's own states and the RE controller visits "
                "others."
            )
        return text
    return None


def _why(
    kpis: Mapping[str, Mapping[str, float]], energy: dict[str, float], num: dict[str, Any], ctx: Mapping[str, Any]
) -> str | None:
    """Why the absolute numbers differ from the paper's: weather, plant, fan share, training."""
    why = ["**Why the absolute numbers differ.**"]
    if "outdoor_mean_C" in ctx:
        why.append(
            f"Weather: {ctx.get('weather', 'the weather file')} over {ctx.get('start')}–{ctx.get('end')} "
            f"has a mean outdoor dry-bulb of {ctx['outdoor_mean_C']:.1f} °C "
            f"(maximum {ctx.get('outdoor_max_C', math.nan):.1f} °C) "
            f"against ≈{TURIN_JULY_MEAN_C:.0f} °C for Turin's July in the paper; solar gains and humidity "
            "(latent load on the wet coil) differ too."
        )
    why.append(
        "Plant: vavlab's AHU, duct network, coil and chiller are Python component models (EIR chiller curves "
        "of the EnergyPlus DataSets, damper–duct–fan network solved together), not the paper's Modelica "
        "Buildings models in Spawn; fan and chiller sizing, part-load curves and the controllers' tuning "
        "differ accordingly."
    )
    why.append("The fan's share of the energy, which bounds the saving on the fan, is in the summary.")
    if ctx.get("quick"):
        why.append(
            f"This is a QUICK run ({ctx.get('n_days', '?')} days, {ctx.get('episodes', '?')} SAC episodes): "
            "the energy covers only those days and the agent is barely trained, so neither the magnitudes "
            "nor the DRL/RE results are comparable with the paper's month and 20 episodes; it demonstrates "
            "the pipeline."
        )
    elif "episodes" in ctx and int(ctx.get("n_seeds") or 0) > 1:
        why.append(
            f"Training: {ctx['episodes']} SAC episodes (paper: 20) for each of {ctx['n_seeds']} seeds; the "
            "spread between the seeds (Seeds paragraph) shows how far one off-policy run can land from another."
        )
    elif "episodes" in ctx:
        why.append(
            f"Training: {ctx['episodes']} SAC episodes (paper: 20), seed {ctx.get('seed', 0)}; a single seed "
            "of an off-policy learner can land far from the paper's policy."
        )
    if "reward_expert" in ctx and "reward_deployment" in ctx:
        r0, rd = float(ctx["reward_expert"]), float(ctx["reward_deployment"])
        num["reward_expert"], num["reward_deployment"] = r0, rd
        better = rd > r0
        num["drl_beats_teacher_reward"] = better
        why.append(
            f"Learning: the deployment episode's reward (Eq. 2) is {rd:.0f} against {r0:.0f} for the A2006 "
            f"episode the agent was warm-started from, so the learned policy "
            f"{'scores better than' if better else 'has not yet surpassed'} its teacher on the paper's own "
            "objective" + ("." if better else "; the paper's agent did, and its savings follow from that.")
        )
    return " ".join(why)


def _computing_time(num: dict[str, Any], ctx: Mapping[str, Any]) -> str | None:
    """Training and deployment wall time against the paper's."""
    if "train_wall_s" in ctx:
        tw = float(ctx["train_wall_s"])
        num["train_wall_s"] = tw
        t = (
            f"**Computing time.** Training ({ctx.get('episodes', '?')} episodes incl. the deployment) took "
            f"{tw / 60.0:.1f} min here (paper: ≈{PAPER_TRAINING_S / 3600.0:.0f} h for 20 episodes on an i9 "
            "workstation)"
        )
        if "deployment_wall_s" in ctx:
            num["deployment_wall_s"] = float(ctx["deployment_wall_s"])
            t += (
                f"; one deployment episode took {float(ctx['deployment_wall_s']):.1f} s "
                f"(paper: ≈{PAPER_DEPLOYMENT_S / 60.0:.0f} min with Spawn)"
            )
        return t + "."
    return None


#: Section anchors the summary links to (GitHub-style slugs of the report's headings).
DISCUSSION_LINK = "[Discussion](#discussion)"
HELDOUT_LINK = "[held-out evaluation](#held-out-evaluation-over-seeds-vavlab-protocol)"


def _verdict(ok: bool) -> str:
    return "**holds**" if ok else "**does not hold**"


def _summary(
    kpis: Mapping[str, Mapping[str, float]], energy: dict[str, float], num: dict[str, Any], ctx: Mapping[str, Any]
) -> list[str]:
    """The summary's "what holds" bullets, from the numbers the paragraphs recorded and the context.

    ``ctx["heldout_best"]``: :func:`vavlab.report.heldout.best_learned` of the protocol (if any);
    ``ctx["heldout_extended"]``: :func:`vavlab.report.heldout.extended_best` (one line for the
    extended actions, when the protocol has extended rows).
    """
    out = []
    pa = PAPER_KPIS["a2006"]
    if "saving_g36_vs_a2006_pct" in num:
        s, p = num["saving_g36_vs_a2006_pct"], num["paper_saving_g36_vs_a2006_pct"]
        out.append(
            f"G36 uses {abs(s):.1f} % {'less' if s >= 0 else 'more'} energy than A2006 (paper: {p:.1f} % less): "
            f"{_verdict(s > 0)}."
        )
    if "drl_saving_in_paper_range" in num:
        sa, sg = num["saving_drl_vs_a2006_pct"], num["saving_drl_vs_g36_pct"]
        pa_, pg = num["paper_saving_drl_vs_a2006_pct"], num["paper_saving_drl_vs_g36_pct"]

        def word(x: float) -> str:
            return f"{abs(x):.1f} % {'less' if x >= 0 else 'more'}"

        bit = (
            f"DRL (paper preset{', median over the seeds' if int(ctx.get('n_seeds') or 0) > 1 else ''}) uses "
            f"{word(sa)} than A2006 and {word(sg)} than G36 (paper: {pa_:.1f} % and {pg:.1f} % less): the paper's "
            f"~18–20 % saving {_verdict(bool(num['drl_saving_in_paper_range']))}"
            + ("" if num["drl_saving_in_paper_range"] else f" ({'larger' if min(sa, sg) >= 17.0 else 'smaller'} here)")
        )
        if ctx.get("quick"):
            bit += " (a QUICK run: barely trained)"
        if "drl_fewer_violations_than_baselines" in num:
            fewer = bool(num["drl_fewer_violations_than_baselines"])
            bit += (
                f"; DRL {'has' if fewer else 'does not have'} fewer ZAT violations than both baselines "
                f"(paper: it has): {_verdict(fewer)}"
            )
        out.append(bit + f". {DISCUSSION_LINK}")
    if "re_vs_drl_pct" in num:
        g, pg_ = num["re_vs_drl_pct"], num["paper_re_vs_drl_pct"]
        out.append(
            f"RE is {g:+.1f} % from the DRL it imitates (paper {pg_:+.1f} %): staying within about 3 % "
            f"{_verdict(bool(num['re_within_3pct_of_drl']))}."
        )
    best = ctx.get("heldout_best")
    if best:
        parts = []
        for b in best:
            lo, hi = b["diff_ci"]
            sig = (
                ""
                if not (math.isfinite(lo) and math.isfinite(hi))
                else (
                    ", below G36 on the paired days"
                    if hi < 0
                    else (", above G36 on the paired days" if lo > 0 else ", paired daily CI includes 0")
                )
            )
            beat = f", {b['n_beat']}/{b['n']} seeds beat G36 within comfort" if b["n_beat"] is not None else ""
            parts.append(f"{b['period']}: {b['label']} {b['vs_g36_pct']:+.1f} % vs G36{beat}{sig}")
        n_better = sum(1 for b in best if b["vs_g36_pct"] < 0)
        num["heldout_best_vs_g36_pct"] = {b["period"]: b["vs_g36_pct"] for b in best}
        out.append(
            f"Best learned row vs G36 on the protocol's test periods — {'; '.join(parts)}: lower median energy "
            f"than G36 on {n_better} of {len(best)} periods. {HELDOUT_LINK}"
        )
    ext = ctx.get("heldout_extended")
    if best and ext:
        # against the paper-action row and the best fixed offset (the row vs G36 is in the line above
        # when it is the best learned row, and in the tables)
        bits = []
        for x in ext:
            extra = [f"{x['vs_paper_pct']:+.1f} % vs its paper-action row"] if math.isfinite(x["vs_paper_pct"]) else []
            if x["fixed_row"] is not None:
                extra.append(f"{x['vs_fixed_pct']:+.1f} % vs the best fixed offset ({x['fixed_row']})")
            bits.append(f"{x['period']}: {x['label']} " + (", ".join(extra) if extra else "–"))
        num["heldout_extended_vs_paper_pct"] = {x["period"]: x["vs_paper_pct"] for x in ext}
        out.append(f"Extended actions (zone offset), median energy — {'; '.join(bits)}. {HELDOUT_LINK}")
    elif "heldout_best" not in ctx:
        out.append(
            "Held-out evaluation over seeds: not in this report (run `vavlab protocol --out <study>/protocol`, "
            "then `vavlab reproduce` again)."
        )
    if "a2006" in kpis and energy.get("a2006"):
        share = float(kpis["a2006"]["energy_fan_kWh"]) / energy["a2006"]
        p_share = pa["energy_fan_kWh"] / pa["energy_total_kWh"]
        fan_cut = pct_saving(pa["energy_fan_kWh"], PAPER_KPIS["drl"]["energy_fan_kWh"])
        ch_cut = pct_saving(pa["energy_chiller_kWh"], PAPER_KPIS["drl"]["energy_chiller_kWh"])
        # the paper DRL's fan and chiller cuts applied to this plant's A2006 split [%]
        here = share * fan_cut + (1.0 - share) * ch_cut
        paper = p_share * fan_cut + (1.0 - p_share) * ch_cut
        num.update(fan_share_a2006=share, paper_fan_share_a2006=p_share, paper_cuts_here_pct=here)
        bit = (
            f"Fan share of A2006's HVAC electricity: {100 * share:.1f} % here vs {100 * p_share:.1f} % in the paper "
            f"({pa['energy_fan_kWh']:.0f} of {pa['energy_total_kWh']:.0f} kWh). The paper's DRL cut fan energy by "
            f"{fan_cut:.0f} % and chiller energy by {ch_cut:.0f} %; the same cuts on this plant's split save "
            f"{here:.1f} % (paper {paper:.1f} %), so the paper's ~20 % is "
            f"{'available' if here >= 17.0 else '**not available**'} here"
        )
        if "g36" in kpis and float(kpis["a2006"]["energy_fan_kWh"]) > 0:
            reset = pct_saving(float(kpis["a2006"]["energy_fan_kWh"]), float(kpis["g36"]["energy_fan_kWh"]))
            p_reset = pct_saving(pa["energy_fan_kWh"], PAPER_KPIS["g36"]["energy_fan_kWh"])
            num["g36_fan_saving_pct"] = reset
            bit += (
                f"; G36's static-pressure reset changes fan energy by {-reset:+.1f} % vs A2006 "
                f"(paper {-p_reset:+.1f} %)"
            )
        out.append(bit + ".")
    return out


def discuss(
    kpis: Mapping[str, Mapping[str, float]],
    *,
    tree_table: pd.DataFrame | None = None,
    context: Mapping[str, Any] | None = None,
) -> Discussion:
    """Write the discussion.

    Parameters
    ----------
    kpis : mapping
        Controller key (``a2006``, ``g36``, ``drl``, ``rules``, ``rules_refined``) -> its KPIs
        (:func:`vavlab.kpi.compute_kpis`).
    tree_table : DataFrame, optional
        :func:`vavlab.report.tables.table4`.
    context : mapping, optional
        ``start``, ``end``, ``n_days``, ``weather`` (file name), ``outdoor_mean_C``,
        ``outdoor_max_C``, ``quick`` (bool), ``episodes``, ``refine``, ``never_fired``
        (action -> rule numbers never fired by the RE deployment), ``refined_iteration``;
        with several seeds ``n_seeds``, ``seeds``, ``representative_seed``, ``seed_energy`` and
        ``seed_zat`` (learned controller key -> seed -> total energy [kWh] / ZAT violation
        [°C·h]), when ``kpis`` holds the medians over the seeds; ``heldout_best``
        (:func:`vavlab.report.heldout.best_learned`, a list; absent: no protocol results).
    """
    ctx = dict(context or {})
    num: dict[str, Any] = {}
    energy = {k: float(v["energy_total_kWh"]) for k, v in kpis.items()}
    # one function per paragraph, in the report's order; each records its numbers in ``num``
    texts = [
        _ordering(energy, num, ctx),
        _savings(energy, num, ctx),
        _seeds(energy, num, ctx),
        _fan_chiller(kpis, num),
        _comfort(kpis, num),
        _rules(tree_table, num, ctx),
        _why(kpis, energy, num, ctx),
        _computing_time(num, ctx),
    ]
    return Discussion([t for t in texts if t], num, _summary(kpis, energy, num, ctx))
