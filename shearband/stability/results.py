"""The map's results: records with the theory beside them, ``D_eff`` fits, onsets.

Plain functions of the point documents of :func:`shearband.stability.measure.
measure_points` (the JSON format is docs/stability_map.md section 3).
"""

from __future__ import annotations

from typing import Any


def map_records(docs: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The map's records: measured slow rates with the theory and the base state beside."""
    from ..compare.stability_map import base_state, theory_slow_rates  # deferred

    out = []
    for doc in docs:
        recs = doc["records"]
        if not recs:
            continue
        r0 = recs[0]
        nu, e, L = r0["area_fraction"], r0["restitution"], r0["box_length"]
        th = theory_slow_rates(nu, e, L, [r["mode"] for r in recs])
        bs = base_state(nu, e, L)
        for r in recs:
            rec = dict(r)
            rec["theory_paper_re"] = th["paper"][r["mode"]]
            rec["theory_enskog_re"] = th["enskog"][r["mode"]]
            rec["temperature_err"] = doc.get("temperature_err")
            rec["pressure_err"] = doc.get("pressure_err")
            rec.update(bs)
            rec["start"] = doc["spec"]["start"]
            rec["psi6_end_max"] = doc.get("psi6_end_max")
            rec["point_cpu_seconds"] = doc["cpu_seconds"]
            out.append(rec)
    return out


def map_fits(
    records: list[dict[str, Any]], k_max: float, theory_points: bool = True
) -> list[dict[str, Any]]:
    r"""One fit per (:math:`\nu_0`, :math:`e`): the DEM's :math:`D_\text{eff}` and :math:`B`.

    The theory's values stand beside them.

    Parameters
    ----------
    records : list of dict
        The map's records (:func:`map_records`).
    k_max : float
        Largest wavenumber :math:`k` of the small-:math:`k` fit, in :math:`1/d`.
    theory_points : bool
        Also fit the theory's rates at the DEM's (:math:`L`, :math:`n`) points.

    Returns
    -------
    list of dict
        One fit per (:math:`\nu_0`, :math:`e`) of :math:`s(k) = \sigma / \varepsilon`:
        ``d_eff`` in :math:`d^2`, ``b4`` in :math:`d^4`, their errors, ``l_min`` in :math:`d`,
        and the theory's values beside them.
    """
    from ..compare.stability_map import DISSIPATIONS, theory_map_fit, theory_small_k  # deferred
    from ..modes.dispersion_fit import banding_box, fit_dispersion  # deferred

    groups: dict[tuple[float, float], list[dict[str, Any]]] = {}
    for r in records:
        key = (round(r["restitution"], 6), round(r["area_fraction"], 3))
        groups.setdefault(key, []).append(r)
    fits = []
    for (e, _), recs in sorted(groups.items()):
        nu = float(sum(r["area_fraction"] for r in recs) / len(recs))
        use = [
            r for r in recs
            if r["rate_re"] is not None and r["k"] <= k_max * (1 + 1e-9) and r["rate_re_err"] > 0
        ]  # fmt: skip
        fit: dict[str, Any] = {
            "restitution": e, "area_fraction": nu, "k_max": k_max,
            "points": [[r["box_length"], r["mode"]] for r in use],
            "units": "s(k) = rate / eps (eps = 2d/L): d_eff in d^2, b4 in d^4 (x shear rate)",
        }  # fmt: skip
        for d in DISSIPATIONS:
            exact = theory_small_k(nu, e, d)
            fit[f"theory_{d}_d_eff"] = exact["d_eff"]
            fit[f"theory_{d}_b4"] = exact["b4"]
            fit[f"theory_{d}_l_min"] = exact["l_min"]
        ks = {r["k"] for r in use}
        if len(use) < 2 or len(ks) < 2:
            fit.update(d_eff=None, d_eff_err=None, b4=None, b4_err=None, chi2_dof=None,
                       reason=f"{len(use)} rates at {len(ks)} distinct k <= k_max")  # fmt: skip
            fits.append(fit)
            continue
        eps = [2.0 / r["box_length"] for r in use]
        res = fit_dispersion(
            [r["k"] for r in use],
            [r["rate_re"] / ep for r, ep in zip(use, eps, strict=True)],
            [r["rate_re_err"] / ep for r, ep in zip(use, eps, strict=True)],
        )
        fit.update(res.to_dict())
        box = banding_box(res)
        fit["l_min"] = box.l_min if box else None
        fit["l_min_err"] = box.l_min_err if box else None
        if theory_points:
            pts = [(r["box_length"], r["mode"]) for r in use]
            for d in DISSIPATIONS:
                tf = theory_map_fit(nu, e, d, pts, k_max=k_max)
                fit[f"theory_{d}_map_d_eff"] = tf.d_eff
                fit[f"theory_{d}_map_d_eff_err"] = tf.d_eff_err
        fits.append(fit)
    return fits


def map_onsets(fits: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per ``e``: where the DEM's ``D_eff`` crosses zero (or the bound), the theory's onset."""
    from ..compare.stability_map import DISSIPATIONS, longwave_onset  # deferred
    from ..modes.dispersion_fit import zero_crossing  # deferred

    out = []
    for e in sorted({f["restitution"] for f in fits}, reverse=True):
        mine = [f for f in fits if f["restitution"] == e and f.get("d_eff") is not None]
        rec: dict[str, Any] = {"restitution": e}
        for d in DISSIPATIONS:
            rec[f"theory_{d}_onset"] = longwave_onset(e, d)
        if mine:
            c = zero_crossing(
                [f["area_fraction"] for f in mine], [f["d_eff"] for f in mine],
                [f["d_eff_err"] for f in mine],
            )  # fmt: skip
            rec.update(onset=c.x0, onset_err=c.x0_err, bracket=c.bracket,
                       significant=c.significant, bound=c.bound)  # fmt: skip
            boxes = [f for f in mine if f.get("l_min") is not None]
            rec["smallest_banding_box"] = (
                min(boxes, key=lambda f: f["l_min"])["l_min"] if boxes else None
            )
        else:
            rec.update(onset=None, onset_err=None, bracket=None, significant=False,
                       bound="no fitted point", smallest_banding_box=None)  # fmt: skip
        out.append(rec)
    return out


def needs_extension(records: list[dict[str, Any]], z: float = 2.0) -> list[tuple[float, float]]:
    r"""The (:math:`e`, :math:`\nu_0`) whose largest box's rate lies within ``z`` errors of zero.

    The rate is that of mode :math:`n = 1`.

    Parameters
    ----------
    records : list of dict
        The map's records (:func:`map_records`).
    z : float
        Number of standard errors.

    Returns
    -------
    list of tuple of float
        The (:math:`e`, :math:`\nu_0`) pairs whose rate is not resolved from zero.
    """
    best: dict[tuple[float, float], dict[str, Any]] = {}
    for r in records:
        if r["mode"] != 1 or r["rate_re"] is None:
            continue
        key = (r["restitution"], round(r["area_fraction"], 3))
        if key not in best or r["box_length"] > best[key]["box_length"]:
            best[key] = r
    return [k for k, r in best.items() if abs(r["rate_re"]) <= z * r["rate_re_err"]]


# ------------------------------------------------------------------------------- command
