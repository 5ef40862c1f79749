"""The run report: ``report.json`` (machine-readable) and ``report.md`` (for people).

:func:`write_report` takes one JSON-safe dict with the keys of :data:`REPORT_KEYS`
and writes both files atomically.  The Markdown states plainly the regime, whether
the theory-derived TDGL grows a band at this nu_0, whether the DEM band grew or
decayed, the Err table beside the paper's, the scaling factors beside the paper's,
the calibrated coefficients with uncertainties, and the stage wall times.  Numbers that do
not exist (NaN) are ``null`` in ``report.json`` (the package's JSON policy,
:mod:`shearband.io.jsonfile`) and ``-`` in ``report.md``.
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
    "system",
    "regime",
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
    "stage_seconds",
    "figures",
    "notes",
)

FIELDS = ("nu", "u", "w", "theta")


def _fmt(v: Any, digits: int = 3) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        if not math.isfinite(v):
            return str(v)
        return f"{v:.{digits}g}"
    return str(v)


def render_markdown(rep: Mapping[str, Any]) -> str:
    """The Markdown text of a report dict (see :data:`REPORT_KEYS`)."""
    lines = [f"# shearband report: scene `{rep['scene']}`", ""]
    if rep.get("description"):
        lines += [str(rep["description"]), ""]
    lines += [f"shearband {rep.get('version')}", ""]
    sysd = rep.get("system") or {}
    if sysd:
        lines += ["## System", "", "| quantity | value |", "| --- | --- |"]
        lines += [f"| {k} | {_fmt(v, 6)} |" for k, v in sysd.items()]
        lines.append("")
    lines += ["## Findings", ""]
    lines += [f"- **Regime (theory):** {rep.get('regime')}"]
    lines += [f"- **Theory-derived TDGL:** {rep.get('theory_band_statement')}"]
    lines += [f"- **DEM band:** {rep.get('dem_band_statement')}", ""]
    coeffs = rep.get("coefficients") or {}
    if coeffs:
        lines += ["## TDGL coefficients used", ""]
        lines += ["| source | sigma_c | q_c | D | beta_bar | gamma_bar | regime |"]
        lines += ["| --- | --- | --- | --- | --- | --- | --- |"]
        for src, c in coeffs.items():
            if c is None:
                lines.append(f"| {src} | (not available) | | | | | |")
                continue
            lines.append(
                f"| {src} | {_fmt(c.get('sigma_c'))} | {_fmt(c.get('q_c'))} | "
                f"{_fmt(c.get('D'))} | {_fmt(c.get('beta_bar'))} | {_fmt(c.get('gamma_bar'))} "
                f"| {c.get('regime', '-')} |"
            )
        lines.append("")
    cal = rep.get("calibration")
    if cal:
        lines += ["## Calibrated coefficients (fit to the DEM band-mode history)", ""]
        lines += ["| coefficient | value | std. error | fitted |", "| --- | --- | --- | --- |"]
        for k, v in (cal.get("values") or {}).items():
            fitted = k in (cal.get("fitted") or [])
            err = (cal.get("stderr") or {}).get(k)
            lines.append(
                f"| {k} | {_fmt(v, 4)} | {_fmt(err if fitted else None, 2)} | "
                f"{'yes' if fitted else 'no (theory)'} |"
            )
        lines += [
            "",
            f"RMS residual of the density modes: {_fmt(cal.get('rms'))}; {cal.get('message', '')}",
            "",
        ]
    hist = rep.get("amplitude_history") or {}
    if hist:
        lines += ["## Band-mode amplitude history", ""]
        lines += [
            "| run | fitted rate (per tau) | std. error | rate after the transient | std. error "
            "| first | last |"
        ]
        lines += ["| --- | --- | --- | --- | --- | --- | --- |"]
        for label, h in hist.items():
            amp = h.get("amplitude") or []
            lines.append(
                f"| {label} | {_fmt(h.get('rate'))} | {_fmt(h.get('rate_stderr'), 2)} | "
                f"{_fmt(h.get('late_rate'))} | {_fmt(h.get('late_rate_stderr'), 2)} | "
                f"{_fmt(amp[0] if amp else None)} | {_fmt(amp[-1] if amp else None)} |"
            )
        late_from = (hist.get("DEM") or {}).get("late_from")
        if late_from is not None:
            lines += [
                "",
                f"Rates after the transient: from tau = {_fmt(late_from)} "
                "(calibration.start_tau) on.",
            ]
        if rep.get("coefficients", {}).get("theory"):
            lines += [
                "",
                f"sigma_c from theory: "
                f"{_fmt(rep['coefficients']['theory'].get('sigma_c'))} per tau.",
            ]
        lines.append("")
    err = rep.get("err_table") or {}
    paper = rep.get("paper_err") or {}
    if err or paper:
        lines += [f"## Err, Eq. (err) ({rep.get('error_mean')})", ""]
        lines += ["| source | " + " | ".join(FIELDS) + " |", "| --- |" + " --- |" * len(FIELDS)]
        for src, e in err.items():
            lines.append(
                f"| {src} (per-time factors) | "
                + " | ".join(_fmt((e or {}).get(f)) for f in FIELDS)
                + " |"
            )
        for src, e in (rep.get("err_table_global") or {}).items():
            lines.append(
                f"| {src} (one global set) | "
                + " | ".join(_fmt((e or {}).get(f)) for f in FIELDS)
                + " |"
            )
        for src, e in (rep.get("err_table_other_mean") or {}).items():
            lines.append(
                f"| {src} (per-time, other mean) | "
                + " | ".join(_fmt((e or {}).get(f)) for f in FIELDS)
                + " |"
            )
        for src, e in paper.items():
            lines.append(f"| paper ({src}) | " + " | ".join(_fmt(e.get(f)) for f in FIELDS) + " |")
        lines.append("")
    sf = rep.get("scaling_factors") or {}
    pf = rep.get("paper_factors") or {}
    if sf or pf:
        lines += ["## Scaling factors, Eq. (scaling)", ""]
        lines += ["| source | tau* | a*_nu | a*_u | a*_w | a*_theta |", "| --- |" + " --- |" * 5]
        rows = [(f"{k} (per-time)", v) for k, v in sf.items()]
        rows += [(f"{k} (global)", v) for k, v in (rep.get("global_scaling_factors") or {}).items()]
        for src, f in rows:
            if not f:
                continue
            a = f.get("a", {})
            lines.append(
                f"| {src} | {_fmt(f.get('tau_star'))} | "
                + " | ".join(_fmt(a.get(x)) for x in FIELDS)
                + " |"
            )
        if pf:
            lines.append(
                f"| paper | {_fmt(pf.get('tau_star'))} | "
                + " | ".join(_fmt(pf.get(f"a_{x}")) for x in FIELDS)
                + " |"
            )
        lines.append("")
    st = rep.get("stage_seconds") or {}
    if st:
        lines += [
            "## Stage wall times",
            "",
            "| stage | seconds | this run |",
            "| --- | --- | --- |",
        ]
        for k, v in st.items():
            if isinstance(v, Mapping):
                lines.append(
                    f"| {k} | {_fmt(v.get('seconds'), 4)} | "
                    f"{'cached' if v.get('cached') else 'ran'} |"
                )
            else:
                lines.append(f"| {k} | {_fmt(v, 4)} | |")
        lines.append("")
    figs = rep.get("figures") or []
    if figs:
        lines += ["## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in figs] + [""]
    notes = rep.get("notes") or []
    if notes:
        lines += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    return "\n".join(lines)


def write_report(out_dir: str | Path, report: Mapping[str, Any]) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.json`` into ``out_dir``.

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
