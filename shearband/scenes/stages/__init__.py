"""The stage bodies of ``shearband run``, one small module per stage family.

Each stage is a thin adapter: it reads its inputs' typed results, calls library functions
and stores a typed result (fields as py-pde storage files, :mod:`shearband.scenes.storage`).
The graph that wires them is :mod:`shearband.scenes.graph`.

================  ==========================================================================
module            stages
================  ==========================================================================
:mod:`.dem`       ``dem`` (the particle run), ``history`` (band-mode history of its groups)
:mod:`.coarse`    ``coarse`` (sample-averaged fields and the profiles of Eqs. barnu-baruy)
:mod:`.theory`    ``theory``, ``calibrate``, ``explicit`` (the TDGL coefficient sources)
:mod:`.tdgl`      ``tdgl_<source>`` (the hybrid TDGL), ``reconstruction_<source>``
:mod:`.hydro`     ``hydro`` (the 1D nonlinear hydrodynamics from the seeded band, per closure)
:mod:`.compare`   ``compare`` (rates, scaling fits, Eq. err, the hydrodynamics beside them)
:mod:`.plots`     ``plots`` (the figures)
:mod:`.report`    ``report`` (report.md, report.json)
================  ==========================================================================

Every stage function has the signature ``func(cfg, inputs, wd, ctx) -> Output``
(:mod:`shearband.scenes.results`): ``ctx`` (progress bars, the scene's name written into the
files' info) is not part of any hash; ``Output`` is the function's return annotation.
"""
