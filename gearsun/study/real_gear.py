"""Does smoothing the backlash err more when the mesh stiffness has
harmonics? The log model (a1 = 60, 685) against the exact dead zone, once
under the paper's harmonic stiffness and once under the paper gear's
rectangular stiffness (one and two tooth pairs, ISO 6336-1 from its
geometry), on the same grids with the study's metrics."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from gearsun.params import Backlash, GearPair, ModelParams
from gearsun.study.compare import compare, num, pct, zones_text
from gearsun.study.folds import fold_convergence
from gearsun.study.optimize_a1 import omega1_readings

#: The models compared with the dead zone.
MODELS = (Backlash.log(60.0), Backlash.log(685.0))
#: Where the period-1 branch's folds are sought under either stiffness: the
#: paper's hysteresis band (0.40-0.56) widened, for the rectangular
#: stiffness moves it.
FOLD_BOUNDS = (0.35, 0.65)
#: What the report keeps of each model's 2T zone (the a1 study's readings).
ZONE_KEYS = ("has_zone", "zone_lower", "zone_upper", "jump")


def real_gear_study(
    gear: GearPair,
    base: ModelParams,
    omega: np.ndarray,
    f_e: np.ndarray,
    bif_omega: np.ndarray,
    figure: Path | None = None,
    store: Path | None = None,
    progress: bool = True,
    workers: int | str | None = None,
    zone_scan: int = 101,
) -> dict[str, Any]:
    """Both comparisons and their headline numbers (JSON): the maps and
    bifurcation diagrams by the study's metrics, the period-1 branch's folds
    (continued over :data:`FOLD_BOUNDS`) and the 2T zone (the a1 study's
    readings, ``zone_scan`` frequencies over its range) of each model;
    ``figure`` gets the rectangular stiffness's maps beside the dead zone's."""
    rect = gear.iso_stiffness()
    out: dict[str, Any] = {
        "stiffness": rect.to_dict(),
        "high": rect.high,
        "low": rect.low,
        "grid": [int(omega.size), int(f_e.size)],
        "bifurcation_omega": int(bif_omega.size),
        "cases": {},
    }
    for case, params in (("harmonic", base), ("rectangular", base.replace(stiffness=rect))):
        cmp = compare(
            list(MODELS),
            reference=Backlash.deadzone(),
            base=params,
            omega=omega,
            f_e=f_e,
            bifurcation_omega=bif_omega,
            corrdim_omegas=(1.05,),
            corrdim_points=2000,
            noise_floor=False,
            store=None if store is None else store / f"real-gear-{case}",
            progress=progress,
            workers=workers,
        )
        if case == "rectangular" and figure is not None:
            cmp.plot(figure)
        chaotic = float(np.mean(cmp.maps[Backlash.deadzone().name].values > 0))
        rows = {}
        for r in cmp.rows:
            if r["model"] == Backlash.deadzone().name:
                continue
            rows[r["model"]] = {
                "accuracy": r["map"]["accuracy"],
                "decided_accuracy": r["map"]["decided_accuracy"],
                "kappa": r["agreement"]["kappa"],
                "kappa_ci": list(r["agreement"]["kappa_ci"]),
                "iou": r["map"]["iou"],
                "correlation": r["map"]["correlation"],
                "zones_map": r["zones_map"],
                "extrema_distance": r["extrema_distance"],
                "npsi_agreement": r["npsi_agreement"],
            }
        ref_row = next(r for r in cmp.rows if r["model"] == Backlash.deadzone().name)
        conv = fold_convergence(
            params,
            a1_values=tuple(m.a1 for m in MODELS),
            bounds=FOLD_BOUNDS,
            doublings=False,
            workers=workers,
        )
        # the three models' zones in one call: one task each, side by side on the pool
        readings = omega1_readings(
            [math.nan, *(m.a1 for m in MODELS)],
            base=params,
            n_scan=zone_scan,
            workers=workers,
            progress=False,
        )
        zone = {
            model.name: {k: reading[k] for k in ZONE_KEYS}
            for model, reading in zip((Backlash.deadzone(), *MODELS), readings, strict=True)
        }
        out["cases"][case] = {
            "chaotic_share": chaotic,
            "deadzone_zones": ref_row["zones_map"],
            "models": rows,
            "folds": {"deadzone": conv["deadzone"], "log": conv["log"]},
            "zone_2T": zone,
        }
    return out


def _num(v: float) -> str:
    return num(v, ".3g")


def _kappa(m: dict[str, Any]) -> str:
    lo, hi = m["kappa_ci"]
    return f"{_num(m['kappa'])} ({_num(lo)}, {_num(hi)})"


def _verdict(harmonic: dict[str, Any], rectangular: dict[str, Any]) -> str:
    """Whether a model errs more under the rectangular stiffness: by kappa,
    and only where the two 90 % intervals do not overlap."""
    (lo_h, hi_h), (lo_r, hi_r) = harmonic["kappa_ci"], rectangular["kappa_ci"]
    pair = f"kappa {_kappa(harmonic)} harmonic, {_kappa(rectangular)} rectangular"
    if hi_r < lo_h:
        return f"errs more under the rectangular stiffness ({pair})"
    if lo_r > hi_h:
        return f"errs less under the rectangular stiffness ({pair})"
    return f"errs about as much under either (the intervals overlap: {pair})"


def real_gear_section(d: dict[str, Any]) -> list[str]:
    """The report's section on the rectangular stiffness."""
    s = d["stiffness"]
    h, r = d["cases"]["harmonic"], d["cases"]["rectangular"]
    lines = [
        "## Beyond the paper: a real gear's rectangular mesh stiffness",
        "",
        "![maps under the rectangular stiffness](figures/real-gear.png)",
        "",
        f"*The paper's gear with the mesh stiffness of its one and two tooth pairs in contact (contact ratio "
        f"{s['contact_ratio']:.4f} from its geometry; ISO 6336-1's single-pair stiffness c' and mean mesh "
        f"stiffness c' (0.75 eps + 0.25) give k = {d['low']:.4f} with one pair and {d['high']:.4f} with two, "
        f"relative to the mean) in place of 1 + alpha cos(omega t), the switches exact stops: Lyapunov maps "
        f"({d['grid'][0]} x {d['grid'][1]}) of the dead zone and the log model, as Fig. 3.*",
        "",
        "Both stiffnesses on the same grids, each model against the exact dead zone under the same stiffness "
        "(the study's metrics; kappa is the agreement beyond chance):",
        "",
        "| model | stiffness | map accuracy: all / decided | kappa (90 % CI) | chaotic IoU | "
        "corr. of lambda | zones at F_e = 0.1 (map) | extrema distance | NPSI agreement |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name in h["models"]:
        for case, c in (("harmonic", h), ("rectangular", r)):
            m = c["models"][name]
            lines.append(
                f"| {name} | {case} | {pct(m['accuracy'])} / {pct(m['decided_accuracy'])} | "
                f"{_kappa(m)} | {_num(m['iou'])} | {_num(m['correlation'])} | {zones_text(m['zones_map'])} | "
                f"{_num(m['extrema_distance'])} | {pct(m['npsi_agreement'])} |"
            )
    verdicts = [f"{name} {_verdict(h['models'][name], r['models'][name])}" for name in h["models"]]
    lines += [
        "",
        f"The dead zone's chaotic share of the map: {pct(h['chaotic_share'])} (harmonic), "
        f"{pct(r['chaotic_share'])} (rectangular); its chaotic zones along F_e = 0.1: "
        f"{zones_text(h['deadzone_zones'])} (harmonic), {zones_text(r['deadzone_zones'])} (rectangular). "
        + ("; ".join(verdicts) + "." if verdicts else ""),
        "",
        "Along the bifurcation diagram over omega (F_e = 0.1), harmonic -> rectangular: "
        + "; ".join(
            f"{name}: extrema distance {_num(h['models'][name]['extrema_distance'])} -> "
            f"{_num(r['models'][name]['extrema_distance'])}, NPSI agreement "
            f"{pct(h['models'][name]['npsi_agreement'])} -> {pct(r['models'][name]['npsi_agreement'])}"
            for name in h["models"]
        )
        + ".",
        "",
        f"The period-1 branch's folds over omega {FOLD_BOUNDS[0]:g}-{FOLD_BOUNDS[1]:g} (continuation), "
        "harmonic -> rectangular: " + "; ".join(_fold_text(name, h, r) for name in _names(h)) + ".",
        "",
        "The 2T zone (the a1 study's reading: "
        "NPSI = 2 with stroboscopic period 1, over omega 0.25-0.50), harmonic -> rectangular: "
        + "; ".join(f"{name}: {_zone_text(h, name)} -> {_zone_text(r, name)}" for name in _names(h))
        + ".",
        "",
    ]
    return lines


def _names(case: dict[str, Any]) -> list[str]:
    """The dead zone first, then the models compared with it."""
    return [Backlash.deadzone().name, *case["models"]]


def _folds_of(case: dict[str, Any], name: str) -> tuple[list[float], float | None]:
    """A model's folds and their largest distance to the dead zone's (None for the dead zone)."""
    if name == Backlash.deadzone().name:
        return case["folds"]["deadzone"], None
    row = next(r for r in case["folds"]["log"] if Backlash.log(r["a1"]).name == name)
    return row["folds"], row["distance"]


def _fold_text(name: str, h: dict[str, Any], r: dict[str, Any]) -> str:
    parts = []
    for case in (h, r):
        f, dist = _folds_of(case, name)
        where = ", ".join(f"{v:.4f}" for v in f) or "none"
        if dist is not None:
            where += (
                f" (off the dead zone's by {_num(dist)})"
                if np.isfinite(dist)
                else " (not as many as the dead zone's)"
            )
        parts.append(where)
    return f"{name}: {parts[0]} -> {parts[1]}"


def _zone_text(case: dict[str, Any], name: str) -> str:
    z = case["zone_2T"][name]
    return f"({z['zone_lower']:.4f}, {z['zone_upper']:.4f})" if z["has_zone"] else "none"
