"""The packaged ``spectrum`` scene: its stage graph and its plots/report stage bodies."""

from dataclasses import dataclass
from pathlib import Path

from shearband.compare.measured_spectrum import agreement
from shearband.compare.spectrum import spectrum_records
from shearband.io import read_json, write_json
from shearband.modes.fluctuation import BranchEstimate
from shearband.params import ContactLaw
from shearband.scenes import load_scene
from shearband.scenes.graph import build_stages, targets
from shearband.scenes.planner import plan
from shearband.scenes.stages.spectrum import (
    SpectrumPlotsConfig,
    SpectrumReportConfig,
    spectrum_plots_stage,
    spectrum_report_stage,
)

E = ContactLaw().restitution
BE = BranchEstimate.from_eigenvalue


def test_spectrum_scene_plans_its_three_stages_from_the_dem_section():
    sc = load_scene("spectrum")
    st = build_stages(sc)
    assert plan(st, targets(sc)) == ["spectrum", "plots", "report"]
    cfg = st["spectrum"].config
    assert cfg.box_length == 60.0
    assert abs(cfg.area_fraction - 0.30) < 1e-3
    assert cfg.restitution == E
    assert cfg.amplitude == 0.3


@dataclass
class _Result:
    value: object


@dataclass
class _Spec:
    file: Path


def test_spectrum_scene_report_and_plots_from_a_measured_spectrum(tmp_path):
    recs = spectrum_records(
        [
            (1, BE("slow", -3e-4 + 0j, 9e-5, 0.0, "fluctuation", lag=5.0)),
            (1, BE("slow", -2.2e-4 + 0j, 8e-6, 0.0, "seeded")),
            (1, BE("acoustic", -5e-3 + 0.02j, 2e-4, 2e-4, "fluctuation", lag=5.0)),
        ],
        0.3, E, 60.0,
    )  # fmt: skip
    run = dict(n=1375, box_length=60.0, area_fraction=0.3, restitution=E, wall_seconds=1.0,
               cpu_seconds_runs=2.0)  # fmt: skip
    f = write_json(
        tmp_path / "spectrum.json",
        {"records": recs, "agreement_n1_slow": agreement(recs), "run": run},
    )
    inputs = {"spectrum": _Result(_Spec(f))}
    rep = spectrum_report_stage(SpectrumReportConfig("spectrum"), inputs, tmp_path)
    text = rep.report_md.read_text()
    assert "| 1 | 0.1047 | slow | seeded |" in text
    assert "difference" in text
    assert read_json(rep.report_json)["records"] == recs
    figs = spectrum_plots_stage(SpectrumPlotsConfig(2), inputs, tmp_path)
    assert (tmp_path / figs.figures[0]).stat().st_size > 5000
