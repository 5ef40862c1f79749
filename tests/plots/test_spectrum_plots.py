"""The spectrum figures are written (PNG) with their labelled content."""

import numpy as np

from shearband.compare.spectrum import spectrum_records, theory_curves
from shearband.modes.fluctuation import BranchEstimate
from shearband.params import ContactLaw
from shearband.plots.spectrum import amplitude_figure, dispersion_figure, nu_scan_figure

E = ContactLaw().restitution
BE = BranchEstimate.from_eigenvalue


def _png(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_dispersion_figure_is_written(tmp_path):
    recs = spectrum_records(
        [
            (1, BE("slow", -2e-4 + 0j, 1e-5, 0.0, "seeded")),
            (1, BE("acoustic", -5e-3 + 0.02j, 3e-4, 4e-4, "fluctuation")),
            (2, BE("fourth", -2e-2 + 0j, 1e-3, 0.0, "fluctuation", flags=("x",))),
        ],
        0.3, E, 60.0,
    )  # fmt: skip
    _png(dispersion_figure(tmp_path / "d.png", recs, theory_curves(0.3, E, 60.0, 0.5, 30)))


def test_nu_scan_and_amplitude_figures_are_written(tmp_path):
    scan = [
        dict(area_fraction=nu, restitution=E, rate_re=-1e-3 / nu, rate_re_err=1e-5)
        for nu in (0.1, 0.2)
    ]
    theory = {(E, "paper"): (np.array([0.1, 0.2]), np.array([-5e-3, -1e-3]))}
    _png(nu_scan_figure(tmp_path / "s.png", scan, theory, {(E, "enskog"): 0.51}))
    pts = [dict(amplitude=a, rate_re=-2e-4, rate_re_err=1e-5) for a in (0.1, 0.3)]
    _png(
        amplitude_figure(
            tmp_path / "a.png", pts, {"paper": (np.array([0.1, 0.3]), np.array([-2e-4, -2.1e-4]))}
        )
    )
