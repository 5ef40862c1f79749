"""Collect the prediction runs of docs/findings.md ("Predicting what was not fitted").

Each case is a scene run (``shearband run CASE.toml --out DIR``) of seeded-band replicas no
measurement used, with ``tdgl.measured`` naming a measured-coefficients file
(``shearband coeffs --from-dem ...``).  This script reads the runs' ``report.json`` and
writes the small results table: per case the DEM's band rate (replica scatter), the rates of
the TDGL with measured and with theory coefficients and of the hydrodynamics, the band
history's chi^2/n against the DEM's replica errors, Eq. (err) per field and the coefficients
with their sources.  Usage::

    python docs/examples/predict_unfitted.py \\
        --case NAME REPORT.json MEASURED.json [ENSKOG_REPORT.json] ... --out OUT.json
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any


def key(name: str) -> str:
    """A plain key of a run's name (``"TDGL (measured)"`` -> ``"tdgl_measured"``)."""
    return name.lower().replace(" (", "_").replace(")", "").replace(", ", "_").replace(" ", "_")


def _keyed(table: dict[str, Any]) -> dict[str, Any]:
    return {key(k): v for k, v in table.items()}


def _rate(h: dict[str, Any]) -> dict[str, Any]:
    err = h.get("rate_stderr")
    ok = err is not None and not (isinstance(err, float) and math.isnan(err))
    return {"rate": h["rate"], "err": err if ok else None, "window": [h["rate_from"], h["rate_to"]]}


def case_table(report: Path, measured: Path, enskog: Path | None = None) -> dict[str, Any]:
    """The results of one case from its report.json and its measured-coefficients file.

    ``enskog``: the report of the same run with ``theory.dissipation = "enskog"``, whose
    theory TDGL is added as ``tdgl_theory_enskog``.
    """
    rep = json.loads(report.read_text())
    hist = rep["amplitude_history"]
    hy = rep["hydro"]
    rates = {name: _rate(h) for name, h in hist.items()}
    rates.update({name: _rate(h) for name, h in hy["amplitude_history"].items()})
    err = {f"TDGL ({s})": v for s, v in rep["err_table"].items()}
    err.update({f"hydro ({c})": v for c, v in hy["err_table"].items()})
    err_err = {f"hydro ({c})": v for c, v in hy["err_stderr"].items()}
    bands = _keyed(rep["hydro"]["band_history_error"])
    if enskog is not None:
        other = json.loads(enskog.read_text())
        rates["TDGL (theory, enskog)"] = _rate(other["amplitude_history"]["TDGL (theory)"])
        err["TDGL (theory, enskog)"] = other["err_table"]["theory"]
        bands["tdgl_theory_enskog"] = other["hydro"]["band_history_error"]["TDGL (theory)"]
        assert other["amplitude_history"]["DEM"] == hist["DEM"], "not the same DEM runs"
    meas = json.loads(measured.read_text())
    dem = rates["DEM"]
    rel = {
        name: (
            r["rate"] / dem["rate"] - 1.0,
            abs(r["rate"] / dem["rate"]) * dem["err"] / abs(dem["rate"]),
        )
        for name, r in rates.items()
        if name != "DEM"
    }
    # the measured TDGL's rate against the DEM's, with both errors: the DEM's replica scatter
    # and the measured sigma_c's (which shifts the TDGL's band rate one to one); positive
    # percentages: a faster decay than the DEM's
    diff = rates["TDGL (measured)"]["rate"] - dem["rate"]
    err_c = meas["entries"]["sigma_c"]["err"]
    both = math.hypot(dem["err"], err_c)
    versus = {
        "difference": diff,
        "err_dem": dem["err"],
        "err_coefficients": err_c,
        "err": both,
        "sigma": (diff / dem["rate"]) / (both / abs(dem["rate"])),
        "percent": 100 * diff / dem["rate"],
        "percent_err": 100 * both / abs(dem["rate"]),
    }
    fit = meas["inputs"].get("dispersion_fit")
    measured_fit = {
        "chi2_dof": None if fit is None else fit["chi2_dof"],
        "error_scale": meas["inputs"].get("error_scale"),
        "sigma_c_err_percent": 100
        * meas["entries"]["sigma_c"]["err"]
        / abs(meas["entries"]["sigma_c"]["value"]),
    }
    return {
        "system": rep["system"],
        "measured_tdgl_vs_dem": versus,
        "measured_fit": measured_fit,
        "replicas": hist["DEM"]["n_replicas"],
        "rates_per_tau": _keyed(rates),
        "rate_relative_to_dem_percent": {
            key(k): {"value": 100 * v, "err": 100 * e} for k, (v, e) in rel.items()
        },
        "dem_measured_slow_rate": {
            "rate": rep["dem_measured_slow_rate"]["rate"],
            "err": rep["dem_measured_slow_rate"]["stderr"],
        },
        "band_history": bands,
        "err_eq": _keyed(err),
        "err_eq_stderr": _keyed(err_err),
        "coefficients": {
            "measured": meas["entries"],
            "theory_enskog": {k: meas["inputs"]["theory"][k] for k in ("sigma_c", "D", "beta_bar")},
            "theory": {
                k: rep["coefficients"]["theory"].get(k)
                for k in ("sigma_c", "D", "beta_bar", "gamma_bar")
            },
            "theory_dissipation": rep["coefficients"]["theory"].get("dissipation"),
        },
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--case", nargs="+", action="append", metavar="NAME REPORT MEASURED [ENSKOG]", required=True
    )
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    doc = {
        "description": (
            "Seeded-band histories no measurement used, DEM vs the TDGL with measured "
            "coefficients (shearband coeffs --from-dem), the TDGL with the theory's and the 1D "
            "hydrodynamics (scene reports; docs/findings.md)."
        ),
        "units": {"rate": "1/tau (tau = eps^2 t)", "err_eq": "Eq. (err), dimensionless"},
        "command": (
            "python docs/examples/predict_unfitted.py --case NAME REPORT MEASURED [ENSKOG] ... "
            "--out OUT"
        ),
        "cases": {
            c[0]: case_table(Path(c[1]), Path(c[2]), Path(c[3]) if len(c) > 3 else None)
            for c in args.case
        },
    }
    Path(args.out).write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
