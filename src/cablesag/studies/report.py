"""``report.md``: the paper's findings beside what our numbers show, finding by finding.

Every verdict is computed from the tables (never written in advance): a finding is marked
*agrees* when our numbers show it at every sample that bears on it, *partly* when they show it
at most samples or only in some studies, and *does not agree* otherwise, with the numbers.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import spearmanr

from cablesag.studies.common import MODELS, StudyTable
from cablesag.studies.poses import pose_table

__all__ = ["Finding", "findings", "report_markdown", "write_report"]

AGREES, PARTLY, DISAGREES = "agrees", "partly", "does not agree"


class Finding:
    """One finding of the paper and what our numbers say about it."""

    def __init__(self, title: str, paper: str, ours: str, verdict: str, why: str) -> None:
        self.title = title
        self.paper = paper
        self.ours = ours
        self.verdict = verdict
        self.why = why

    def markdown(self, number: int) -> str:
        return (
            f"### {number}. {self.title}: **{self.verdict}**\n\n"
            f"- *Paper:* {self.paper}\n"
            f"- *Ours:* {self.ours}\n"
            f"- *Why:* {self.why}\n"
        )


def _col(table: StudyTable, name: str, model: str) -> np.ndarray:
    return np.asarray(table.column(name, model), dtype=float)


def _cm(x: float) -> str:
    return f"{100 * x:.2f} cm"


def _mm(x: float) -> str:
    return f"{1000 * x:.2f} mm"


def _len(x: float) -> str:
    """A length [m] in a readable unit."""
    if abs(x) >= 0.01:
        return _cm(x)
    if abs(x) >= 1e-5:
        return _mm(x)
    return f"{x:.1e} m"


def _ratio_range(r: np.ndarray) -> str:
    return f"median {np.median(r):.2f}, range {np.min(r):.2f} to {np.max(r):.2f}"


def _fraction(flags: np.ndarray) -> str:
    return f"{int(np.sum(flags))}/{flags.size}"


def _rank_corr(a: np.ndarray, b: np.ndarray) -> float:
    """Spearman's rank correlation, NaN when it is undefined (fewer than 3 or constant)."""
    if a.size < 3 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return float("nan")
    return float(spearmanr(a, b).statistic)


def _verdict(all_ok: bool, most_ok: bool) -> str:
    return AGREES if all_ok else (PARTLY if most_ok else DISAGREES)


def _studies(tables: dict[str, StudyTable]) -> list[tuple[str, StudyTable]]:
    return [(n, t) for n, t in tables.items() if len(t) and "hefty-r2" in t.models]


def findings(tables: dict[str, StudyTable], workspace: Any = None) -> list[Finding]:
    """The paper's findings, each set beside our numbers, from the study tables.

    Parameters
    ----------
    tables : dict of StudyTable
        The trajectory, payload and poses tables (any of them).
    workspace : WorkspaceStudy, optional
        The workspace study's result, for the finding on the valid workspace (Sec. IV).
    """
    out: list[Finding] = []
    studies = _studies(tables)
    ws = _workspace_finding(workspace)
    if not studies:
        return [ws] if ws is not None else out

    # 1. hefty-r2 gives the best accuracy (Fig. 3, Fig. 4, Table I).
    parts, best_all, best_some = [], True, False
    for name, t in studies:
        others = [m for m in ("massless", "elastic", "hefty-r1") if m in t.models]
        r2 = _col(t, "dX", "hefty-r2")
        best = np.all([r2 < _col(t, "dX", m) for m in others], axis=0)
        text = (
            f"{name}: hefty-r2 has the smallest dX of the paper's four models at "
            f"{_fraction(best)} samples (median {_len(float(np.median(r2)))})"
        )
        if "elastic" in t.models:
            e = _col(t, "dX", "elastic")
            text += (
                f", the elastic model beats it at {_fraction(e < r2)} (median "
                f"{_len(float(np.median(e)))})"
            )
        if name == "payload" and "elastic" in t.models:
            mass = _col(t, "mass", "hefty-r2")
            flip = mass[_col(t, "dX", "elastic") < r2]
            if flip.size:
                text += f", from {flip.min():.0f} kg up"
        if "hefty-r3" in t.models:
            text += (
                f"; hefty-r3 (order 3, beyond the paper) median "
                f"{_len(float(np.median(_col(t, 'dX', 'hefty-r3'))))}"
            )
        parts.append(text)
        best_all &= bool(best.all())
        best_some |= bool(best.mean() > 0.5)
    eta_r2 = np.concatenate([_col(t, "eta_max", "hefty-r2") for _, t in studies])
    dl_r2 = np.concatenate([_col(t, "dL", "hefty-r2") for _, t in studies])
    length = float(np.median(dl_r2 / eta_r2**2))
    out.append(
        Finding(
            "hefty-r2 (Simplified_R2) is the most accurate model",
            "Simplified_R2, with cable mass and elasticity (eq. 31 to order 2 of R), gives the "
            "best accuracy along the trajectory (Fig. 3), against payload (Fig. 4) and at the "
            "12 poses (Table I).",
            "; ".join(parts) + ".",
            _verdict(best_all, best_some),
            "eq. 31 to order 2 drops the R^3 term of ds/dx, R = (H/EA) cosh(mu x + C1) ~ eta, "
            "so hefty-r2's L0 is too short by about eta^2 L: our dL(hefty-r2) / eta_max^2 has "
            f"median {length:.1f} m, the length of CoGiRo's cables. That is 0.1 mm at "
            "eta ~ 3e-3 (210 kg) but about 1 mm at eta ~ 1e-2 (500-800 kg). The elastic "
            "model's eq. 32, L / (1 + tau/EA), is the exact length of a straight elastic cable "
            "(every order of R); it misses the sag's extra length (about nu^2 L / 24, "
            "hundredths of a millimetre at these loads) and, mostly, the cable's own weight, "
            "which its massless tensions leave out: about w L = 6 N per cable, hence "
            "w L^2 / EA ~ 0.2 mm of stretch whatever the payload (the flat elastic dL of the "
            "payload figure). So hefty-r2 wins at light loads, where eta^2 L is small, and the "
            "elastic model at heavy ones; hefty-r3 (order 3) removes the truncation and is "
            "within micrometres of the reference everywhere. The paper's experiments (210 kg) "
            "sit where hefty-r2 does win. Around 500 kg the two are within a factor of about "
            "1.5 and which one wins depends on the pose (at the payload study's point, up to "
            "the crossover mass above); the paper does not give the path of its Fig. 3.",
        )
    )

    # 1b. The bar: hefty-r2 below massless and hefty-r1 everywhere.
    viol = []
    for name, t in studies:
        r2 = _col(t, "dX", "hefty-r2")
        for m in ("massless", "hefty-r1"):
            if m in t.models:
                bad = r2 >= _col(t, "dX", m)
                if bad.any():
                    viol.append(f"{name}: {int(bad.sum())} samples where hefty-r2 >= {m}")
    out.append(
        Finding(
            "hefty-r2 is below massless and hefty-r1 at every sample",
            "implied by Fig. 3, Fig. 4 and Table I (hefty-r2 best everywhere).",
            "no exception in any study." if not viol else "exceptions: " + "; ".join(viol) + ".",
            AGREES if not viol else DISAGREES,
            "the cable stretch (tension L / EA, several cm on CoGiRo's 8 m to 12 m cables at "
            "1 kN to 3 kN, EA = 287 kN) dominates the error of the models that ignore it.",
        )
    )

    # 2. massless and hefty-r1 similar.
    parts, close_all, close_most = [], True, True
    for name, t in studies:
        if not {"massless", "hefty-r1"} <= set(t.models):
            continue
        r = _col(t, "dX", "hefty-r1") / _col(t, "dX", "massless")
        rl = _col(t, "dL", "hefty-r1") / _col(t, "dL", "massless")
        gap = np.median(_col(t, "dX", "massless") / _col(t, "dX", "hefty-r2"))
        close = (r > 0.5) & (r < 2.0)
        parts.append(
            f"{name}: dX(hefty-r1)/dX(massless) {_ratio_range(r)}; dL ratio {_ratio_range(rl)}; "
            f"both are {gap:.0f} times hefty-r2's dX (median)"
        )
        close_all &= bool(close.all())
        close_most &= bool(close.mean() > 0.5)
    out.append(
        Finding(
            "massless and hefty-r1 have similar accuracy",
            "the massless model and Simplified_R1 (mass only, Kozak's length) have a similar "
            "accuracy, lower than Simplified_R2 (Fig. 3, Table I).",
            "; ".join(parts) + ". 'Similar' is read here as within a factor 2.",
            _verdict(close_all, close_most),
            "the sag adds only about L nu^2 / 24 to a cable's length (hundredths of a "
            "millimetre at nu = 0.01, a millimetre at nu = 0.05 on a 10 m cable), while the "
            "stretch both models leave out is several centimetres, so they err alike; "
            "hefty-r1 is the slightly worse, since its sag correction (L0 above the chord) "
            "adds to lengths that are already too long.",
        )
    )

    # 3. elastic close to hefty-r2.
    parts, close_all, close_most = [], True, True
    for name, t in studies:
        if not {"elastic", "massless"} <= set(t.models):
            continue
        e = _col(t, "dX", "elastic")
        r2 = _col(t, "dX", "hefty-r2")
        ms = _col(t, "dX", "massless")
        # Closer to hefty-r2 than to massless, on a log scale.
        close = np.abs(np.log(e / r2)) < np.abs(np.log(e / ms))
        parts.append(
            f"{name}: dX(elastic) median {_len(float(np.median(e)))} against hefty-r2 "
            f"{_len(float(np.median(r2)))} and massless {_len(float(np.median(ms)))}; "
            f"elastic is nearer hefty-r2 than massless (log scale) at {_fraction(close)} samples"
        )
        close_all &= bool(close.all())
        close_most &= bool(close.mean() > 0.5)
    out.append(
        Finding(
            "the elastic model comes close to hefty-r2",
            "the elastic model (eq. 32, straight cable) and Simplified_R2 give similar lengths "
            "(Fig. 3) and the elastic model's accuracy is quite close to Simplified_R2's "
            "(Table I): elasticity has a large impact.",
            "; ".join(parts) + ".",
            _verdict(close_all, close_most),
            "both models include the stretch tension L / EA, the dominant effect on CoGiRo "
            "(EA = 287 kN, so 3-4 cm per kN of tension on 8-12 m cables), which the massless and "
            "hefty-r1 models leave out. What is left is below a millimetre: for the elastic "
            "model the sag's extra length and the massless analysis' tensions, for hefty-r2 "
            "the truncation of eq. 31 (see finding 1).",
        )
    )

    # 4 & 5. Payload: elasticity matters more, nu_max falls, eta_max rises.
    pay = tables.get("payload")
    if pay is not None and len(pay) and "hefty-r2" in pay.models:
        mass = _col(pay, "mass", "hefty-r2")
        order = np.argsort(mass)
        mass = mass[order]
        nu = _col(pay, "nu_max", "hefty-r2")[order]
        eta = _col(pay, "eta_max", "hefty-r2")[order]
        nu_down = bool(np.all(np.diff(nu) < 0))
        eta_up = bool(np.all(np.diff(eta) > 0))
        out.append(
            Finding(
                "nu_max falls and eta_max rises with the payload",
                "as the payload grows, nu_max decreases (the parabolic approximation gets "
                "better) while eta_max increases (the cable strain gets larger): a trade-off "
                "of the simplified models (Fig. 4).",
                f"from {mass[0]:.0f} kg to {mass[-1]:.0f} kg, nu_max goes from {nu[0]:.4f} to "
                f"{nu[-1]:.4f} ({'strictly decreasing' if nu_down else 'not monotonic'}) and "
                f"eta_max from {eta[0]:.2e} to {eta[-1]:.2e} "
                f"({'strictly increasing' if eta_up else 'not monotonic'}), simplified analysis.",
                AGREES if (nu_down and eta_up) else (PARTLY if (nu_down or eta_up) else DISAGREES),
                "H grows with the supported weight, so nu = w x_b / H falls as 1/mass and "
                "eta = tension / EA rises about linearly with it.",
            )
        )
        gap_parts = []
        gap_ok = True
        for base in ("massless", "hefty-r1"):
            if base not in pay.models:
                continue
            g = _col(pay, "dX", base)[order]
            rho = _rank_corr(mass, g)
            gap_parts.append(
                f"dX({base}) goes from {_len(g[0])} to {_len(g[-1])} (rank correlation with "
                f"mass {rho:+.2f})"
            )
            gap_ok &= bool(rho > 0.9)
        r2 = _col(pay, "dX", "hefty-r2")[order]
        out.append(
            Finding(
                "elasticity matters more as the payload grows",
                "the impact of elasticity becomes more visible when the payload increases; "
                "Simplified_R2 stays the best (Fig. 4).",
                "; ".join(gap_parts)
                + f"; hefty-r2 stays at {_len(float(r2.min()))} to {_len(float(r2.max()))} "
                "(whether it stays the best: finding 1).",
                AGREES if gap_ok else PARTLY,
                "the stretch the mass-only models leave out is tension L / EA, and the tensions "
                "grow with the payload.",
            )
        )

    # 6. Poses: accuracy worse near the boundary, where nu_max is large.
    poses = tables.get("poses")
    if poses is not None and len(poses) and "hefty-r2" in poses.models:
        names = [str(n) for n in poses.column("pose", "hefty-r2")]
        nu = _col(poses, "nu_max", "hefty-r2")
        parts, ok_all, ok_any = [], True, False
        for m in ("hefty-r2", "massless"):
            if m not in poses.models:
                continue
            d = _col(poses, "dX", m)
            rho = _rank_corr(nu, d)
            centre = [d[i] for i, n in enumerate(names) if n in ("P1", "P2")]
            edge = [d[i] for i, n in enumerate(names) if n in ("P4", "P5", "P6", "P7", "P8")]
            extra = ""
            if centre and edge:
                extra = (
                    f", mean dX at P1-P2 {_len(float(np.mean(centre)))} against P4-P8 "
                    f"{_len(float(np.mean(edge)))}"
                )
                ok_all &= bool(np.mean(edge) > np.mean(centre))
                ok_any |= bool(np.mean(edge) > np.mean(centre))
            parts.append(f"{m}: rank correlation of dX with nu_max {rho:+.2f}{extra}")
            ok_all &= bool(rho > 0)
            ok_any |= bool(rho > 0)
        out.append(
            Finding(
                "accuracy degrades towards the workspace boundary, where nu_max grows",
                "good accuracy near the centre (P1, P2, small nu_max); lower accuracy near the "
                "boundary (P4-P8), where nu_max and eta_max are larger (Table I; measured on the "
                "real robot).",
                "; ".join(parts)
                + f"; nu_max ranges over {nu.min():.4f} to {nu.max():.4f} across the poses.",
                _verdict(ok_all, ok_any),
                "nu_max does grow towards the boundary, but through the far cables, which are "
                "long, flat and lightly loaded (large x_b, small H): their sag barely moves the "
                "platform. The error of a model comes from the length it gets wrong (the "
                "stretch, or eq. 31's truncation) times how much the platform drops for it, "
                "and near a side the heavily loaded near cables are steep, so the platform is "
                "stiffer vertically than at the centre, where all eight cables are at about "
                "28 degrees. In simulation the boundary is therefore not worse. The paper's "
                "Table I is measured on the real robot, whose errors also include "
                "calibration, pulley geometry and the uncertain Young's modulus (17 to 120 "
                "GPa per the data sheet), which a simulation with the nominal cable cannot "
                "reproduce.",
            )
        )

    # 7. Beyond the paper: order 3 of eq. 31 and the cost of the linearisation.
    parts = []
    for name, t in studies:
        if not {"hefty-r3", "elastic-catenary", "exact"} <= set(t.models):
            continue
        dl2 = _col(t, "dL", "hefty-r2")
        dl3 = _col(t, "dL", "hefty-r3")
        dl_e = _col(t, "dL", "elastic")
        lin = _col(t, "dX", "elastic-catenary")
        exact = _col(t, "dX", "exact")
        parts.append(
            f"{name}: max dL hefty-r2 {_len(float(dl2.max()))}, hefty-r3 "
            f"{_len(float(dl3.max()))}, elastic {_len(float(dl_e.max()))}; dX with the "
            f"reference lengths of the simplified analysis up to {_len(float(lin.max()))}, "
            f"with the exact analysis up to {float(exact.max()):.1e} m"
        )
    if parts:
        out.append(
            Finding(
                "truncation of eq. 31 and the linearisation of eq. 20 (beyond the paper)",
                "eq. 31 is given to order 3 of R but used to order 1 and 2; the simplified "
                "static analysis (eq. 20, 23) is assumed good enough for the tensions.",
                "; ".join(parts) + ".",
                "finding of ours",
                "the order-3 term of eq. 31 is worth about eta^2 L (finding 1): hefty-r3 brings "
                "dL from hefty-r2's fraction of a millimetre down to micrometres, the level of the "
                "reference itself. What then remains in hefty-r3's dX is the linearisation of "
                "eq. 20: even the exact elastic-catenary lengths computed with the simplified "
                "analysis' H put the platform off by the amount shown (micrometres on CoGiRo, "
                "since nu_max stays below 0.05), while with the exact analysis' H it lands on its "
                "target to solver precision, the self-check of the whole chain.",
            )
        )
    if ws is not None:
        out.append(ws)
    return out


def _workspace_finding(workspace: Any) -> Finding | None:
    """Sec. IV: the valid part of the simplified WFW shrinks as nu_min falls."""
    sweep = getattr(workspace, "sweep", None)
    if sweep is None:
        return None
    nu = np.asarray(sweep.nu_min, dtype=float)
    valid = np.asarray(sweep.size("valid"), dtype=float)  # (masses, nu_min)
    simplified = np.asarray(sweep.size("simplified"), dtype=float)
    masses = np.asarray(sweep.masses, dtype=float)
    order = np.argsort(nu)[::-1]  # nu_min falling
    steps = np.diff(valid[:, order], axis=1)
    shrinks = steps <= 0
    k = int(np.argmin(np.abs(masses - np.median(masses))))
    share = valid[k, order] / np.where(simplified[k] > 0, simplified[k], np.nan)
    ours = (
        f"at {masses[k]:g} kg the valid part of the simplified WFW is "
        + ", ".join(
            f"{100 * f:.0f} % at nu_min = {nu[j]:g}" for f, j in zip(share, order, strict=True)
        )
        + f"; it never grows as nu_min falls at {int(np.all(shrinks, axis=1).sum())}/"
        f"{masses.size} masses from {masses.min():g} to {masses.max():g} kg "
        "(table in the Workspace section)"
    )
    return Finding(
        "the simplified model's valid workspace shrinks as its validity bound tightens",
        "for eq. 20 to hold, H >= w x_b / nu_min (eq. 22, 25); with a fixed tau_max the part "
        "of the WFW where the simplified model is valid shrinks as tau_min = w x_b / nu_min "
        "grows, i.e. as nu_min falls (Sec. IV).",
        ours + ".",
        _verdict(bool(shrinks.all()), bool(shrinks.mean() > 0.5)),
        "raising every cable's lower bound to w x_b / nu_min removes first the poses with long, "
        "flat, lightly loaded cables (large x_b, small H), the outer and lower parts of the "
        "workspace; a heavier payload raises every H and so widens the valid part, until the "
        "tension limits make the WFW itself shrink.",
    )


def speed_finding(speed: Any) -> Finding | None:
    """Beyond the paper: the exact model's one-pose IK time against the simplified one's, as
    this run measured them (`cablesag.studies.speed`)."""
    if speed is None:
        return None
    us = 1e6
    simplified, exact = (np.asarray(t, dtype=float) for t in (speed.simplified, speed.exact))
    ours = (
        f"one pose of inverse kinematics with a prepared solver (`cablesag.ik_solver`), "
        f"{speed.poses} calls each on random poses at {speed.mass:g} kg "
        f"({100 * speed.feasible:.0f} % feasible), timed in this run: the simplified analysis "
        f"with hefty-r2 cables median {np.median(simplified) * us:.0f} us (99th percentile "
        f"{np.percentile(simplified, 99) * us:.0f} us), the exact analysis with elastic-"
        f"catenary cables median {np.median(exact) * us:.0f} us (99th percentile "
        f"{np.percentile(exact, 99) * us:.0f} us): {speed.ratio:.1f} times the simplified"
    )
    fast = float(np.median(exact)) <= 1e-4  # within a tenth of a 1 kHz control period
    return Finding(
        "the exact model at control-loop speed (beyond the paper)",
        "the exact model (elastic catenary, exact static analysis) is impractical in "
        "real-time environments, especially for the inverse kinematics and the tension "
        "distribution (Sec. I): the reason for the simplified model.",
        ours + ".",
        "finding of ours",
        (
            "compiled, the exact analysis is a few Newton iterations over the simplified start, "
            "each a handful of elastic-catenary inverses: it costs a small multiple of the "
            "simplified model's time and fits well inside a 1 kHz control period, so the "
            "simplification is no longer needed for speed; it stays useful for its closed "
            "forms (eq. 31) and its linear feasibility test (the workspace)."
            if fast
            else "on this machine in this run the exact solve took more than 100 us a pose: "
            "the comparison above is what it measured."
        ),
    )


def _stats_table(tables: dict[str, StudyTable]) -> str:
    lines = [
        "| study | model | median dL | max dL | median dX | max dX | median nu_max | max eta_max |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, t in tables.items():
        for m in t.models:
            dl, dx = _col(t, "dL", m), _col(t, "dX", m)
            lines.append(
                f"| {name} | {m} | {_len(float(np.median(dl)))} | {_len(float(dl.max()))} | "
                f"{_len(float(np.median(dx)))} | {_len(float(dx.max()))} | "
                f"{np.median(_col(t, 'nu_max', m)):.4f} | {_col(t, 'eta_max', m).max():.2e} |"
            )
    return "\n".join(lines) + "\n"


def _workspace_section(result: Any, out_dir: Path) -> str:
    ws = getattr(result, "workspace", None)
    lines = ["## Workspace (Sec. IV)\n"]
    if ws is None:
        lines.append("The workspace study did not run (see Notes, or it was not asked for).\n")
        return "\n".join(lines)
    text = None
    for attr in ("markdown", "summary_markdown", "summary"):
        value = getattr(ws, attr, None)
        if callable(value):
            value = value()
        if isinstance(value, str):
            text = value
            break
    if text is None and isinstance(ws, dict):
        text = "\n".join(f"- {k}: {v}" for k, v in ws.items())
    lines.append(text if text is not None else str(ws))
    pngs = sorted(p.name for p in out_dir.glob("workspace*.png"))
    for name in pngs:
        lines.append(f"\n![{name}]({name})")
    return "\n".join(lines) + "\n"


def write_report(result: Any, robot: Any, path: str | Path, *, quick: bool = False) -> Path:
    """Write ``report.md`` for the results of ``reproduce`` (atomically).

    Parameters
    ----------
    result : ReproduceResult
        Tables, files and timings of the run.
    robot : Robot
        The robot the studies ran on.
    path : str or Path
        Markdown file to write.
    quick : bool
        The run was a quick one (few samples): said at the top.

    Returns
    -------
    Path
        The file written.
    """
    from cablesag.output import atomic_path

    path = Path(path)
    text = report_markdown(result, robot, path.parent, quick=quick)
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return path


def report_markdown(result: Any, robot: Any, out_dir: Path, *, quick: bool = False) -> str:
    """The text of ``report.md``; ``out_dir`` holds the run's figures it shows."""
    tables: dict[str, StudyTable] = result.tables
    when = _dt.datetime.now().strftime("%Y-%m-%d %H:%M")
    EA = np.unique(np.asarray(robot.EA))
    w = np.unique(np.asarray(robot.w))
    text = [
        f"# Nguyen et al. (IROS 2013) reproduced on {robot.name}\n",
        f"Generated by cablesag on {when}"
        + (" — **quick run, few samples: not the full study**" if quick else "")
        + ".\n",
        "Models: " + ", ".join(f"`{m}`" for m in MODELS) + ". `elastic-catenary` is the "
        "paper's reference (elastic catenary at the simplified analysis' H, so its dL is 0); "
        "`exact` is the elastic catenary at the H of the exact static analysis. dL (eq. 33) is "
        "the largest difference of unstrained length to the reference over the cables; dX "
        "(eq. 34) is the distance between the commanded centre of mass and the one reached "
        "when each model's lengths drive the robot with elastic-catenary cables (forward "
        "statics). nu_max (eq. 35) and eta_max (eq. 36) are those of the analysis feeding "
        "the model (massless for `massless` and `elastic`, simplified for the hefty models "
        "and the reference, exact for `exact`).\n",
        f"Robot: {robot.m} cables, EA = {', '.join(f'{v:.4g}' for v in EA)} N, "
        f"w = {', '.join(f'{v:.5g}' for v in w)} N/m, tension limits "
        f"{float(np.min(robot.tension_min)):g}-{float(np.max(robot.tension_max)):g} N, "
        f"platform {float(robot.mass):g} kg.\n",
        "## Run\n",
        _run_table(result),
        "## Findings\n",
    ]
    found = findings(tables, getattr(result, "workspace", None))
    speed = speed_finding(getattr(result, "speed", None))
    if speed is not None:
        found.append(speed)
    for k, f in enumerate(found, start=1):
        text.append(f.markdown(k))
    text.append("## Numbers per study and model\n")
    text.append(_stats_table(tables))
    if "poses" in tables and len(tables["poses"]):
        text.append("## Table I, simulated\n")
        text.append(
            "Centre of mass commanded (X_t) and reached with each model's lengths, dX in cm, "
            "and the simplified analysis' nu_max and eta_max. The paper's measured values are "
            "not reproduced here (they are measurements on the real robot).\n"
        )
        text.append(pose_table(tables["poses"]))
    calibration = getattr(result, "calibration", None)
    if calibration is not None:
        text.append(calibration.markdown)
    pulley_study = getattr(result, "pulleys", None)
    if pulley_study is not None:
        text.append(pulley_study.markdown)
    text.append(_workspace_section(result, out_dir))
    text.append(_figures_section(out_dir))
    text.append(_failures_section(tables))
    notes = list(getattr(result, "notes", []))
    if notes:
        text.append("## Notes\n")
        text.extend(f"- {n}" for n in notes)
        text.append("")
    return "\n".join(text)


def _run_table(result: Any) -> str:
    lines = ["| study | samples | rows | seconds |", "|---|---|---|---|"]
    for name, secs in result.seconds.items():
        t = result.tables.get(name)
        if t is not None:
            n = len(t) // max(len(t.models), 1)
            lines.append(f"| {name} | {n} | {len(t)} | {secs:.1f} |")
        else:
            lines.append(f"| {name} | | | {secs:.1f} |")
    lines.append(f"| total | | | {sum(result.seconds.values()):.1f} |")
    settings = result.tables.get("trajectory")
    extra = ""
    if settings is not None:
        s = settings.settings
        wp = "; ".join("(" + ", ".join(f"{v:g}" for v in p) + ")" for p in s.get("waypoints", []))
        extra = (
            f"\nTrajectory: {s.get('mass', 0):.0f} kg, waypoints of the centre of mass {wp} m, "
            f"rest-to-rest smoothed trapezoidal moves, v_max {s.get('v_max', 0):g} m/s, "
            f"a_max {s.get('a_max', 0):g} m/s^2, smoothing time {s.get('smoothing_time', 0):g} "
            f"s, sampled at {s.get('rate', 0):g} Hz.\n"
        )
    pay = result.tables.get("payload")
    if pay is not None:
        c = pay.settings.get("com", [0, 0, 0])
        extra += (
            f"\nPayload: centre of mass ({c[0]:g}, {c[1]:g}, {c[2]:g}) m, masses "
            f"{min(pay.settings.get('masses', [0])):g} to "
            f"{max(pay.settings.get('masses', [0])):g} kg.\n"
        )
    return "\n".join(lines) + "\n" + extra


def _figures_section(out_dir: Path) -> str:
    lines = ["## Figures\n"]
    captions = {
        "trajectory.png": "Trajectory study (cf. Fig. 3).",
        "payload.png": "Payload study (cf. Fig. 4).",
        "poses.png": "Static poses (cf. Table I and Fig. 5).",
        "robot_sag.png": "The robot with its sagging cables (sag exaggerated, see the figure).",
        "pulleys.png": "Swivel pulleys: each model's error with the pulleys ignored and modelled.",
    }
    for name, caption in captions.items():
        if (out_dir / name).exists():
            lines.append(f"{caption}\n\n![{name}]({name})\n")
    if len(lines) == 1:
        lines.append("No figures were written (run without `--no-plots`).\n")
    return "\n".join(lines)


def _failures_section(tables: dict[str, StudyTable]) -> str:
    fails: Sequence[tuple[str, str]] = [(n, f) for n, t in tables.items() for f in t.failures]
    lines = ["## Samples left out\n"]
    if not fails:
        lines.append(
            "None: every sample of every study was feasible and every forward statics converged.\n"
        )
    else:
        lines.append("These samples are not in the tables (never written as NaN):\n")
        lines.extend(f"- {n}: {f}" for n, f in fails)
        lines.append("")
    return "\n".join(lines)
