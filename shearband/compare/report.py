"""The run report: ``report.json`` (machine-readable) and ``report.md`` (for people).

:func:`write_report` takes one JSON-safe dict with the keys of :data:`REPORT_KEYS`
and writes both files atomically.  The Markdown states plainly the regime, whether
the theory-derived TDGL grows a band at this nu_0, whether the DEM band grew or
decayed, the Err table beside the paper's, the scaling factors beside the paper's,
the calibrated coefficients with uncertainties, the field files and the stage wall times; the
DEM's measured slow rate (optional key ``dem_measured_slow_rate``) beside the fitted band rate;
its first lines state the answer (:func:`shearband.compare.statements.answer`).  Numbers that do
not exist (NaN) are ``null`` in ``report.json`` (the package's JSON policy,
:mod:`shearband.io.jsonfile`) and ``-`` in ``report.md``, where a missing rate says why
("not fitted: no band above noise"); no table cell is ever ``nan``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..io import to_jsonable, write_json, write_text_atomic

#: Keys every report has (values may be None where a stage did not run).
REPORT_KEYS: tuple[str, ...] = (
    "scene",
    "description",
    "version",
    "answer",
    "summary",
    "system",
    "regime",
    "theory_by_dissipation",
    "coefficient_sources",
    "coefficients",
    "theory_band_statement",
    "dem_band_statement",
    "amplitude_history",
    "calibration",
    "err_table",
    "paper_err",
    "error_mean",
    "scaling_factors",
    "paper_factors",
    "fields",
    "stage_seconds",
    "figures",
    "notes",
)

FIELDS = ("nu", "u", "w", "theta")

#: What a table cell says for a number that does not exist.
MISSING = "-"


def _fmt(v: Any, digits: int = 3) -> str:
    """A table cell: numbers to ``digits`` significant digits; no number is never "nan"."""
    if v is None:
        return MISSING
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, float)):
        if not math.isfinite(v):
            return MISSING
        return f"{v:.{digits}g}"
    return str(v).replace("|", "\\|")


def _row(cells: list[Any]) -> str:
    return "| " + " | ".join(c if isinstance(c, str) else _fmt(c) for c in cells) + " |"


def _table(head: list[str], rows: list[list[Any]]) -> list[str]:
    return [_row(list(head)), "| " + " | ".join("---" for _ in head) + " |"] + [
        _row(r) for r in rows
    ]


def _rate_cells(h: Mapping[str, Any]) -> list[str]:
    """Rate, error, window and error method of an amplitude history (the reason if none)."""
    rate = h.get("rate")
    if rate is None or not math.isfinite(rate):
        return [
            str(h.get("rate_note") or "not fitted: no band above noise"),
            MISSING,
            MISSING,
            MISSING,
        ]
    window = f"{_fmt(h.get('rate_from'))}..{_fmt(h.get('rate_to'))}"
    n = h.get("n_replicas") or 1
    method = str(h.get("rate_method") or MISSING)
    if n > 1:
        method += f" ({n} replicas)"
    return [_fmt(rate), _fmt(h.get("rate_stderr"), 2), window, method]


def _answer(rep: Mapping[str, Any]) -> list[str]:
    ans = rep.get("answer") or {}
    if not ans:
        return []
    return [f"**{ans.get('question')}** " + " ".join(ans.get("lines") or []), ""]


def _coefficients(rep: Mapping[str, Any]) -> list[str]:
    coeffs = rep.get("coefficients") or {}
    if not coeffs:
        return []
    eqs = rep.get("equations") or {}
    names = {3: "cubic, Eq. (hybrid_GL3_red)", 5: "quintic, Eq. (hybrid_GL5_red)"}
    rows = []
    for src, c in coeffs.items():
        if c is None:
            rows.append([src, "not available (see the notes)"] + [MISSING] * 6)
            continue
        ran = names.get(eqs[src], "did not run") if src in eqs else MISSING
        rows.append(
            [src] + [c.get(k) for k in ("sigma_c", "q_c", "D", "beta_bar", "gamma_bar")]
            + [str(c.get("regime", MISSING)), ran]
        )  # fmt: skip
    head = ["source", "sigma_c", "q_c", "D", "beta_bar", "gamma_bar", "regime", "TDGL equation run"]
    out = ["## TDGL coefficients used", ""] + _table(head, rows) + [""]
    both = rep.get("theory_by_dissipation") or {}
    if len(both) > 1:
        rows = [
            [d] + [v.get(k) for k in ("sigma_c", "D", "beta_bar", "gamma_bar", "theta0")]
            + [str(v.get("regime", MISSING))]
            for d, v in both.items()
        ]  # fmt: skip
        head = ["theory dissipation", "sigma_c", "D", "beta_bar", "gamma_bar", "theta_0", "regime"]
        out += ["Both dissipation options of the theory:", ""] + _table(head, rows) + [""]
    return out + _closures(rep)


#: Rows of the side-by-side closures table: (key, label).
CLOSURE_ROWS: tuple[tuple[str, str], ...] = (
    ("sigma_c", "sigma_c (per tau)"), ("q_c", "q_c"), ("D", "D"), ("beta_bar", "beta_bar"),
    ("gamma_bar", "gamma_bar"), ("regime", "regime"), ("theta0", "theta_0 ((U/2)^2)"),
)  # fmt: skip
CLOSURE_COLUMNS: tuple[str, ...] = ("paper", "enskog", "measured")


def _closures(rep: Mapping[str, Any]) -> list[str]:
    """The theory with the paper, Enskog and measured closures (or how to get the last)."""
    tc = rep.get("theory_closures")
    if not tc:
        return [
            "Theory with measured closures: not computed; give the scene `theory.rheology = "
            '"FILE"`, a `shearband rheology --restitution E --area-fractions LO:HI:N --out FILE` '
            "document covering this nu_0, to add the measured column beside paper and Enskog.",
            "",
        ]
    rows = [
        [label] + [(tc.get(c) or {}).get(key) for c in CLOSURE_COLUMNS]
        for key, label in CLOSURE_ROWS
    ]
    mc = tc.get("measured_closures") or {}
    lo, hi = (mc.get("nu_range") or [None, None])[:2]
    out = ["Theory with three closures (paper: Table I and Eq. (chi) as printed; enskog: "
           "Enskog dissipation; measured: the DEM's pressure, viscosity and cooling, fitted "
           f"over nu = {_fmt(lo)}..{_fmt(hi)} from `{tc.get('file')}`):", ""]  # fmt: skip
    out += _table(["quantity", *CLOSURE_COLUMNS], rows) + [""]
    theo = mc.get("theoretical") or {}
    if theo:
        out += ["Still theoretical in the measured column: " + ", ".join(theo) + ".", ""]
    out += [f"{n}." for n in tc.get("notes") or []]
    return out


def _calibration(cal: Mapping[str, Any] | None) -> list[str]:
    if not cal:
        return []
    values = cal.get("values") or {}
    fitted = set(cal.get("fitted") or [])
    undetermined = set(cal.get("undetermined") or [])
    intervals = cal.get("intervals") or {}
    prior = (cal.get("prior") or {}).get("width") or {}
    rows = []
    for k, v in values.items():
        if k in fitted and cal.get("success"):
            lo, hi = (intervals.get(k) or [None, None])[:2]
            rows.append([k, _fmt(v, 4), f"{_fmt(lo, 4)} .. {_fmt(hi, 4)}", prior.get(k), "fitted"])
        elif k in undetermined or (k in fitted and not cal.get("success")):
            rows.append(
                [k, "theory value kept", MISSING, prior.get(k), "not determined by the data"]
            )
        elif v is not None:
            rows.append([k, _fmt(v, 4), MISSING, MISSING, "theory value (not fitted)"])
    head = ["coefficient", "value", "68 % interval (profile likelihood)", "prior width", "status"]
    out = ["## Calibrated coefficients (fit to the DEM band-mode history)", ""]
    out += _table(head, rows)
    out += [
        "",
        f"Residual RMS of the density modes {_fmt(cal.get('rms'))} (noise {_fmt(cal.get('noise'))}"
        f" per mode part); chi^2 = {_fmt(cal.get('chi2'))} for {cal.get('dof')} degrees of "
        f"freedom; {'converged' if cal.get('converged') else 'did NOT converge'}.",
        "",
    ]
    return out


def _history(rep: Mapping[str, Any]) -> list[str]:
    hist = rep.get("amplitude_history") or {}
    if not hist:
        return []
    rows = []
    hydro = (rep.get("hydro") or {}).get("amplitude_history") or {}
    for label, h in {**hist, **hydro}.items():
        amp = h.get("amplitude") or []
        rows.append([label] + _rate_cells(h) + [amp[0] if amp else None, amp[-1] if amp else None])
    head = ["run", "rate (per tau)", "std. error", "fitted tau", "error from", "first", "last"]
    measured = rep.get("dem_measured_slow_rate")
    if measured:  # theory-free, beside the fitted one (same units, per tau)
        rows.append(
            [f"DEM, measured slow rate of mode {measured.get('mode')}"] + _slow_cells(measured)
        )
    out = ["## Band-mode amplitude history", ""] + _table(head, rows) + [""]
    dem = hist.get("DEM") or {}
    if dem.get("signal"):
        out += [f"DEM rate fitted to the {dem['signal']}; first/last are 2|c_m|.", ""]
    if measured:
        out += [
            "The measured slow rate is theory-free: the slow branch of the layering mode's "
            "number, momentum and energy sums (`modes/layering`, recorded during the DEM), "
            "converted from 1/(2d/U) to 1/tau with eps^2.",
            "",
        ]
    return out


def _pm(value: Any, error: Any, digits: int = 3) -> str:
    """``value +- error`` (just the value where the error does not exist)."""
    if error is None or not isinstance(error, (int, float)) or not math.isfinite(error):
        return _fmt(value, digits)
    return f"{_fmt(value, digits)} +- {_fmt(error, 2)}"


def _every(n: int, rows: int = 13) -> list[int]:
    """At most ``rows`` indices of ``range(n)``, evenly spread, the last included."""
    step = max(1, math.ceil(n / rows))
    idx = list(range(0, n, step))
    return idx + ([n - 1] if n and idx[-1] != n - 1 else [])


def hydro_lines(rep: Mapping[str, Any]) -> list[str]:
    """The hydrodynamics beside the DEM and the TDGL: band history, its deviations, modes."""
    hy = rep.get("hydro") or {}
    if not hy:
        return []
    out = ["## Band history: DEM, TDGL and hydrodynamics", ""]
    dem = (rep.get("amplitude_history") or {}).get("DEM") or {}
    dev = hy.get("band_history_error") or {}
    modes = hy.get("modes") or {}
    signed = "projection" in dem
    band = hy.get("band_history") or {}
    tau = band.get("tau") or []
    if tau:
        labels = [k for k in band if k not in ("tau", "DEM", "DEM_stderr")]
        rows = [
            [_fmt(tau[i]), _pm(band["DEM"][i], (band.get("DEM_stderr") or [None] * len(tau))[i])]
            + [band[k][i] for k in labels]
            for i in _every(len(tau))
        ]
        what = "2 Re[c_m exp(-i phi_0)]" if signed else "2|c_m|"
        out += [f"Band amplitude against tau (DEM: {what}, replica mean +- its standard error; "
                "the models: 2|c_m|):", ""]  # fmt: skip
        out += _table(["tau", "DEM", *labels], rows) + [""]
    if dev:
        rows = [
            [label, d.get("chi2_per_point"), d.get("threshold"), d.get("follows"), d.get("err"),
             f"{_fmt(d.get('from'))}..{_fmt(d.get('to'))}", d.get("n_points")]
            for label, d in dev.items()
        ]  # fmt: skip
        head = ["model", "chi^2/n", "follows if <=", "follows the DEM", "Err of the history",
                "tau", "n"]  # fmt: skip
        out += ["Band history against the DEM's replica errors:", ""] + _table(head, rows) + [""]
    sentence = (hy.get("placement") or {}).get("sentence")
    if sentence:
        out += [sentence, ""]
    tau = modes.get("tau") or []
    if tau and modes.get("modes"):
        labels = [k for k in modes if k not in ("tau", "modes", "DEM", "DEM_stderr")]
        ms = [str(m) for m in modes["modes"]]
        head = ["tau"] + [f"DEM n={m}" for m in ms]
        head += [f"{k} n={m}" for k in labels for m in ms]
        rows = [
            [_fmt(tau[i])]
            + [_pm(modes["DEM"][m][i], modes["DEM_stderr"][m][i]) for m in ms]
            + [modes[k][m][i] for k in labels for m in ms]
            for i in _every(len(tau))
        ]
        out += ["Density modes 2|c_n| against tau, mode by mode (DEM: replica mean +- its "
                "standard error):", ""]  # fmt: skip
        out += _table(head, rows) + [""]
    for closure, why in (hy.get("skipped") or {}).items():
        out += [f"Hydrodynamics ({closure}) not run: {why}.", ""]
    return out


def _slow_cells(m: Mapping[str, Any]) -> list[Any]:
    """The measured slow rate's cells of the history table (the reason in words if none)."""
    window = m.get("window_tau") or [None, None]
    if not m.get("resolved"):
        return [
            str(m.get("note") or "not resolved"),
            MISSING,
            MISSING,
            str(m.get("method") or MISSING),
            MISSING,
            MISSING,
        ]
    return [
        _fmt(m.get("rate")),
        _fmt(m.get("stderr"), 2),
        f"{_fmt(window[0])}..{_fmt(window[1])}",
        str(m.get("method") or MISSING),
        MISSING,
        MISSING,
    ]


def measured_slow_rate_line(rep: Mapping[str, Any]) -> str | None:
    """The findings line: the measured slow rate beside the fitted band rate (or why not)."""
    m = rep.get("dem_measured_slow_rate")
    if not m:
        return None
    fitted = (rep.get("amplitude_history") or {}).get("DEM") or {}
    rate = fitted.get("rate")
    beside = (
        f"; the rate fitted to the band amplitude is {_fmt(rate)} +- "
        f"{_fmt(fitted.get('rate_stderr'), 2)} per tau"
        if isinstance(rate, (int, float)) and math.isfinite(rate)
        else ""
    )
    if not m.get("resolved"):
        return f"- **DEM measured slow rate (mode {m.get('mode')}):** {m.get('note')}{beside}"
    return (
        f"- **DEM measured slow rate (mode {m.get('mode')}, theory-free):** "
        f"{_fmt(m.get('rate'))} +- {_fmt(m.get('stderr'), 2)} per tau; {m.get('method')}"
        f"{beside}"
    )


def _errors(rep: Mapping[str, Any]) -> list[str]:
    err = rep.get("err_table") or {}
    paper = rep.get("paper_err") or {}
    if not err and not paper:
        return []
    rows = []
    for key, label in (
        ("err_table", "per-time factors"),
        ("err_table_global", "one global set"),
        ("err_table_other_mean", "per-time, other mean"),
    ):
        for src, e in (rep.get(key) or {}).items():
            rows.append([f"{src} ({label})"] + [(e or {}).get(f) for f in FIELDS])
    hy = rep.get("hydro") or {}
    for closure, e in (hy.get("err_table") or {}).items():
        se = (hy.get("err_stderr") or {}).get(closure) or {}
        cells: list[Any] = [_pm((e or {}).get(f), se.get(f)) for f in FIELDS]
        rows.append([f"hydro ({closure}) (no fitted factors)", *cells])
    rows += [[f"paper ({src})"] + [e.get(f) for f in FIELDS] for src, e in paper.items()]
    out = [f"## Err, Eq. (err) ({rep.get('error_mean')})", ""] + _table(["source", *FIELDS], rows)
    if hy.get("err_table"):
        out += [
            "",
            "The hydrodynamics is compared as it is, with no fitted factor (the TDGL rows fit "
            "tau*, a*_X, zeta*_X of Eq. (scaling)); its error is propagated from the DEM "
            "profiles' standard errors.",
        ]
    return out + [""]


def _scaling(rep: Mapping[str, Any]) -> list[str]:
    sf = rep.get("scaling_factors") or {}
    pf = rep.get("paper_factors") or {}
    if not sf and not pf:
        return []
    rows = [(f"{k} (per-time)", v) for k, v in sf.items()]
    rows += [(f"{k} (global)", v) for k, v in (rep.get("global_scaling_factors") or {}).items()]
    body = [
        [src, f.get("tau_star")] + [(f.get("a") or {}).get(x) for x in FIELDS]
        for src, f in rows
        if f
    ]
    if pf:
        body.append(["paper", pf.get("tau_star")] + [pf.get(f"a_{x}") for x in FIELDS])
    head = ["source", "tau*", "a*_nu", "a*_u", "a*_w", "a*_theta"]
    return ["## Scaling factors, Eq. (scaling)", ""] + _table(head, body) + [""]


def render_markdown(rep: Mapping[str, Any]) -> str:
    """The Markdown text of a report dict (see :data:`REPORT_KEYS`); the answer comes first."""
    lines = [f"# shearband report: scene `{rep['scene']}`", ""]
    lines += _answer(rep)
    if rep.get("description"):
        lines += [f"Scene: {rep['description']} (shearband {rep.get('version')})", ""]
    lines += ["## Findings", ""]
    lines += [f"- **Regime (theory):** {rep.get('regime')}"]
    lines += [f"- **Theory-derived TDGL:** {rep.get('theory_band_statement')}"]
    lines += [f"- **DEM band:** {rep.get('dem_band_statement')}"]
    slow = measured_slow_rate_line(rep)
    lines += [slow] if slow else []
    place = ((rep.get("hydro") or {}).get("placement") or {}).get("sentence")
    lines += ([f"- **DEM, TDGL and hydrodynamics:** {place}"] if place else []) + [""]
    sysd = rep.get("system") or {}
    if sysd:
        lines += ["## System", ""] + _table(
            ["quantity", "value"], [[k, _fmt(v, 6)] for k, v in sysd.items()]
        )
        lines.append("")
    lines += _history(rep)
    lines += hydro_lines(rep)
    lines += _coefficients(rep)
    lines += _calibration(rep.get("calibration"))
    lines += _errors(rep)
    lines += _scaling(rep)
    fields = rep.get("fields") or []
    if fields:
        lines += ["## Field files (py-pde FileStorage, `pde.FileStorage(path)`)", ""]
        lines += _table(
            ["stage", "name", "path", "holds"],
            [
                [f["stage"], f["name"], f"`{f['path']}`", str(f.get("quantity") or MISSING)]
                for f in fields
            ],
        )
        lines.append("")
    st = rep.get("stage_seconds") or {}
    if st:
        rows = []
        for k, v in st.items():
            if isinstance(v, Mapping):
                rows.append([k, _fmt(v.get("seconds"), 3), "cached" if v.get("cached") else "ran"])
            else:
                rows.append([k, _fmt(v, 3), MISSING])
        lines += ["## Stage wall times", ""] + _table(["stage", "seconds", "this run"], rows) + [""]
    figs = rep.get("figures") or []
    if figs:
        lines += ["## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in figs] + [""]
    notes = rep.get("notes") or []
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    return "\n".join(lines)


def write_report(out_dir: str | Path, report: Mapping[str, Any]) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.json`` into ``out_dir``.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Directory to write into (created if missing).
    report : mapping of str
        The report, with every key of :data:`REPORT_KEYS` (numbers in the units its entries
        name; written with the package's JSON policy, NaN as null).

    Returns
    -------
    tuple of pathlib.Path
        The paths of ``report.md`` and ``report.json``.

    Raises
    ------
    ValueError
        If a key of :data:`REPORT_KEYS` is missing.
    """
    missing = [k for k in REPORT_KEYS if k not in report]
    if missing:
        raise ValueError(f"report is missing keys {missing}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    safe = to_jsonable(report)  # the package's JSON policy: NaN is null, complex [re, im]
    jp, mp = out / "report.json", out / "report.md"
    write_json(jp, safe)
    write_text_atomic(mp, render_markdown(safe))
    return mp, jp
