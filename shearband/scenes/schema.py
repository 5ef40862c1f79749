"""The scene schema: the one declarative source of truth for scene files.

A scene is a TOML file with the sections listed in :data:`SCHEMA`.  Every key is
declared once here, with its type, default, valid range and documentation;
:mod:`shearband.scenes.loader` validates against it and :func:`scene_reference`
renders the scene-file reference (Markdown) from it, so the docs are never written
twice.  Units are the paper's (mass ``m``, length ``d``, time ``2d/U``, slow time
``tau = eps^2 t``) except where a key says otherwise (the contact law is quoted in
the paper's ``m U^2/d^2`` and ``m U/d``, like Sec. III A).

The module is longer than 600 lines because it is one declarative table: every key of every
section with its type, range and documentation, read (and reviewed) in one place.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

#: Marker of a key without default (it must be given).
REQUIRED: Any = object()

#: Names of the coarse-grained fields (Eqs. cgdn, cgvv, cgtm).
FIELD_NAMES: tuple[str, ...] = ("nu", "u", "w", "theta")

#: Figures the plotting stage can produce (paper Figs. 1-4 and diagnostics).
FIGURE_NAMES: tuple[str, ...] = (
    "fig1_density",
    "fig2_fields",
    "profiles",
    "errors",
    "amplitude_history",
    "spectrum",
)

#: What a scene name may be: it names the run directory (``$SHEARBAND_RUNS/<name>``), so
#: a plain name, never a path.
SCENE_NAME_PATTERN: str = r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}"
SCENE_NAME_RULE: str = (
    "a plain name of 1 to 64 letters, digits, '.', '_' or '-', starting with a letter or digit"
)

#: Coefficient sources of a TDGL run.
COEFFICIENT_SOURCES: tuple[str, ...] = ("theory", "calibrated", "explicit", "measured")


@dataclass(frozen=True)
class Key:
    """One scene key.

    Parameters
    ----------
    name : str
        Key name inside its section.
    type : str
        One of ``"int"``, ``"float"``, ``"str"``, ``"bool"``, ``"list[float]"``,
        ``"list[int]"``, ``"list[str]"``.
    doc : str
        One-line documentation (units included).
    default : object
        Default value, or :data:`REQUIRED`.
    nullable : bool
        Whether the key may be absent with no value (``None``; TOML has no null,
        so "null" means "not given").
    low, high : float, optional
        Valid range of numbers (of every item for lists).
    low_open, high_open : bool
        Whether the bound itself is excluded.
    choices : tuple of str, optional
        Allowed values of strings (of every item for lists).
    min_items, max_items : int, optional
        Length limits of lists.
    pattern : str, optional
        Regular expression a string must match in full.
    pattern_doc : str
        The rule of ``pattern`` in words (shown in the reference and in messages).
    """

    name: str
    type: str
    doc: str
    default: Any = REQUIRED
    nullable: bool = False
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[str, ...] | None = None
    min_items: int | None = None
    max_items: int | None = None
    pattern: str | None = None
    pattern_doc: str = ""

    @property
    def required(self) -> bool:
        """Whether the key has no default and is not nullable."""
        return self.default is REQUIRED and not self.nullable

    def range_text(self) -> str:
        """Human-readable valid range ("" when unrestricted)."""
        parts = []
        if self.low is not None or self.high is not None:
            lo = "-inf" if self.low is None else f"{self.low:g}"
            hi = "inf" if self.high is None else f"{self.high:g}"
            left = "(" if self.low_open or self.low is None else "["
            right = ")" if self.high_open or self.high is None else "]"
            parts.append(f"{left}{lo}, {hi}{right}")
        if self.choices is not None:
            parts.append("one of " + ", ".join(repr(c) for c in self.choices))
        if self.min_items is not None or self.max_items is not None:
            n_lo = self.min_items if self.min_items is not None else 0
            n_hi = self.max_items if self.max_items is not None else "inf"
            parts.append(f"{n_lo}..{n_hi} items")
        if self.pattern is not None:
            parts.append(self.pattern_doc or f"matching {self.pattern}")
        return "; ".join(parts)


@dataclass(frozen=True)
class Section:
    """A TOML table of the scene file."""

    name: str
    doc: str
    keys: tuple[Key, ...] = field(default_factory=tuple)

    def key(self, name: str) -> Key:
        """The key called ``name`` (KeyError if undeclared)."""
        for k in self.keys:
            if k.name == name:
                return k
        raise KeyError(name)

    @property
    def names(self) -> tuple[str, ...]:
        """Declared key names in order."""
        return tuple(k.name for k in self.keys)


_POS: dict[str, Any] = {"low": 0.0, "low_open": True}

SCHEMA: tuple[Section, ...] = (
    Section(
        "scene",
        "Identity of the scene.",
        (
            Key(
                "name",
                "str",
                "Scene name; names the default output directory.",
                pattern=SCENE_NAME_PATTERN,
                pattern_doc=SCENE_NAME_RULE,
            ),
            Key("description", "str", "Free text shown in the report.", default=""),
            Key(
                "workflow",
                "str",
                "What the run does: 'compare' (the DEM beside the hybrid TDGL, its figures and "
                "report; every section below) or 'spectrum' (the layering spectroscopy of the "
                "[dem] box: the measured dispersion against the theory's branches).",
                default="compare",
                choices=("compare", "spectrum"),
            ),
        ),
    ),
    Section(
        "dem",
        "The DEM system (paper Sec. III A). Give exactly one of box_length and area_fraction; "
        "give restitution or eta_n, not both.",
        (
            Key("n", "int", "Number of disks N.", low=2),
            Key("box_length", "float", "Box side L in d.", nullable=True, default=None, **_POS),
            Key(
                "area_fraction",
                "float",
                "Mean area fraction nu_0 = N pi / (4 L^2) (sets L).",
                nullable=True,
                default=None,
                low=0.0,
                high=0.9069,
                low_open=True,
                high_open=True,
            ),
            Key(
                "k_n", "float", "Spring constant in m U^2/d^2 (paper: 500).", default=500.0, **_POS
            ),
            Key(
                "eta_n",
                "float",
                "Dashpot constant in m U/d (paper: 1.0); ignored if restitution is given.",
                nullable=True,
                default=None,
                low=0.0,
            ),
            Key(
                "restitution",
                "float",
                "Normal restitution coefficient e (sets eta_n from k_n, Eq. (e)).",
                nullable=True,
                default=None,
                low=0.0,
                high=1.0,
                low_open=True,
            ),
            Key(
                "dt",
                "float",
                "Time step in 2d/U (default t_c/20; at most t_c/10).",
                nullable=True,
                default=None,
                **_POS,
            ),
            Key(
                "seed",
                "int",
                "Random seed of the initial state.",
                default=0,
                low=0,
                high=2**63 - 1,
            ),
            Key(
                "initial",
                "str",
                "Initial state: 'random' (paper: random positions, linear shear + noise) or "
                "'seeded' (imposed layer nu(y) = nu_0 (1 + a cos(2 pi m y / L))).",
                default="random",
                choices=("random", "seeded"),
            ),
            Key(
                "seed_amplitude",
                "float",
                "Relative amplitude a of the seeded layer.",
                default=0.0,
                low=0.0,
                high=1.0,
                high_open=True,
            ),
            Key("seed_mode", "int", "Mode number m of the seeded layer.", default=1, low=1),
            Key(
                "until_tau",
                "float",
                "End of the run in tau = eps^2 t (default: the largest compare tau).",
                nullable=True,
                default=None,
                **_POS,
            ),
            Key(
                "replicas",
                "int",
                "Independent DEM runs of the scene (seeds derived from seed; replica 0 has seed "
                "itself), run in parallel on the local cores: the band history and its rate "
                "are averaged over them (the rate's error from their scatter); the fields and "
                "figures come from replica 0.",
                default=1,
                low=1,
                high=64,
            ),
            Key(
                "checkpoint_seconds",
                "float",
                "Wall-clock interval between checkpoints in s.",
                default=120.0,
                **_POS,
            ),
        ),
    ),
    Section(
        "compare",
        "Times and sampling of the DEM-vs-TDGL comparison (paper Sec. III D).",
        (
            Key(
                "taus",
                "list[float]",
                "Times tau of the comparison (paper: 0, 4.8, 11.2, 20).",
                default=[0.0, 4.8, 11.2, 20.0],
                low=0.0,
                min_items=1,
            ),
            Key(
                "samples",
                "int",
                "Snapshots averaged per time (paper: 100).",
                default=100,
                low=1,
            ),
            Key(
                "sample_every",
                "int",
                "Steps between the samples of one time.",
                default=20,
                low=1,
            ),
            Key(
                "error_mean",
                "str",
                "What the bar of Eq. (err) averages: 'ratio_of_means' = sqrt(<(X_DEM - "
                "X_TDGL)^2> / <X_TDGL^2>) or 'mean_of_ratios' = sqrt(<(X_DEM - X_TDGL)^2 / "
                "X_TDGL^2>), <.> over zeta points and times.",
                default="ratio_of_means",
                choices=("ratio_of_means", "mean_of_ratios"),
            ),
            Key(
                "scaling",
                "str",
                "Scaling factors of Eq. (scaling): 'per_time' (zeta*_X(tau) per time, as the "
                "paper) or 'global' (one zeta*_X for all times).",
                default="per_time",
                choices=("per_time", "global"),
            ),
            Key(
                "wavenumber_drift",
                "str",
                "q_zeta(tau) of Eq. (Abarbar) in the reconstruction: 'none' (q_c: the "
                "x-averaged layering band has no streamwise wavenumber, so no Kelvin drift) or "
                "'paper' (q_c - tau as printed, the zeta component of a sheared wavevector of "
                "streamwise wavenumber eps; its carrier winds up within a few tau).",
                default="none",
                choices=("none", "paper"),
            ),
            Key(
                "amplitude_scaling",
                "str",
                "Perturbation per amplitude: 'physical' (Abar times the record's eigenvector, "
                "which carries eps^(1/2) since A = eps A_1 = eps^(1/2) Abar) or 'literal' "
                "(Abar times the unit eigenvector, Eqs. tdgl_nu-tdgl_th as printed).",
                default="physical",
                choices=("physical", "literal"),
            ),
            Key(
                "history_points",
                "int",
                "Times (evenly spaced in tau) at which the DEM band amplitude is recorded.",
                default=20,
                low=2,
            ),
        ),
    ),
    Section(
        "coarse",
        "Coarse graining (paper Eqs. cgdn, cgvv, cgtm).",
        (
            Key(
                "width",
                "float",
                "Kernel width w in d: psi(z) = exp(-(z/w)^2) / (pi w^2) (paper: 1).",
                default=1.0,
                **_POS,
            ),
            Key("grid", "int", "Grid cells per box side.", default=128, low=8),
            Key(
                "fields",
                "list[str]",
                "Fields wanted.",
                default=list(FIELD_NAMES),
                choices=FIELD_NAMES,
                min_items=1,
            ),
        ),
    ),
    Section(
        "theory",
        "Theory-derived coefficients (Jenkins-Richman model, paper Sec. II).",
        (
            Key(
                "dissipation",
                "str",
                "Dissipation rate: 'paper' (Eq. (chi) as printed) or 'enskog' (twice that).",
                default="paper",
                choices=("paper", "enskog"),
            ),
            Key(
                "rheology",
                "str",
                "A `shearband rheology --out` JSON file (relative: to the scene file's "
                "directory): the report then shows the theory with the paper, Enskog and "
                "measured closures side by side.",
                nullable=True,
                default=None,
            ),
        ),
    ),
    Section(
        "tdgl",
        "The hybrid TDGL run (Eqs. hybrid_GL3_red, hybrid_GL5_red).",
        (
            Key("order", "int", "3 (cubic) or 5 (quintic).", default=3, low=3, high=5),
            Key(
                "grid",
                "list[int]",
                "Grid cells (n_xi, n_zeta) on the periodic [-1, 1)^2 domain.",
                default=[64, 64],
                low=4,
                min_items=2,
                max_items=2,
            ),
            Key("dt", "float", "Time step in tau.", default=0.005, **_POS),
            Key(
                "sources",
                "list[str]",
                "Coefficient sources, the first is the primary one of the figures and Err "
                "table: 'theory', 'calibrated' (fitted to this scene's DEM), 'explicit' "
                "([tdgl.explicit]), 'measured' (tdgl.measured; added when that is given).",
                default=["theory", "calibrated"],
                choices=COEFFICIENT_SOURCES,
                min_items=1,
            ),
            Key(
                "initial",
                "str",
                "Initial amplitude: 'dem' (demodulated from the DEM profile at the first "
                "compare time, xi-uniform), 'dem2d' (demodulated row by row from the 2D "
                "coarse-grained DEM density at the first compare time, so streamwise "
                "structure is carried and sheared away by the Lees-Edwards operator) or "
                "'noise' (random, tdgl.noise).",
                default="dem",
                choices=("dem", "dem2d", "noise"),
            ),
            Key("noise", "float", "Amplitude of the random initial state.", default=1e-3, low=0),
            Key("seed", "int", "Random seed of the TDGL initial state.", default=0, low=0),
            Key(
                "until_tau",
                "float",
                "End of the TDGL run in tau (default: 4 x the DEM's; the scaling fit of Eq. "
                "(scaling) evaluates X_TDGL at tau / tau*, so tau* >= DEM end / this).",
                nullable=True,
                default=None,
                **_POS,
            ),
            Key(
                "projections",
                "int",
                "Times (evenly spaced) at which the zeta-projection Abarbar is stored.",
                default=201,
                low=2,
            ),
            Key(
                "measured",
                "str",
                "A `shearband coeffs --from-dem ... --out` JSON file (relative: to the scene "
                "file's directory), TDGL coefficients measured in the DEM: a TDGL run with "
                "them (source 'measured') beside the theory's, and a 'TDGL (measured)' row "
                "in the report.",
                nullable=True,
                default=None,
            ),
        ),
    ),
    Section(
        "tdgl.explicit",
        "User-given TDGL coefficients (used when 'explicit' is in tdgl.sources), in the "
        "paper's scaled units.",
        (
            Key("sigma_c", "float", "Growth rate sigma_c (scaled by eps^2).", nullable=True),
            Key("q_c", "float", "Critical wavenumber q_c in zeta units.", nullable=True),
            Key("D", "float", "Diffusion coefficient Dbar.", nullable=True),
            Key("beta_bar", "float", "Cubic coefficient betabar.", nullable=True),
            Key("gamma_bar", "float", "Quintic coefficient gammabar.", nullable=True),
            Key(
                "eigenvector",
                "list[float]",
                "(nu_qc, u_qc, w_qc, theta_qc), real, paper's form (nu, i u, i w, theta), "
                "normalised like the theory module (nu_qc = 1); the record carries "
                "eps^(1/2) times it (physical perturbation = Abar phi e^(i q zeta) + c.c.).",
                nullable=True,
                min_items=4,
                max_items=4,
            ),
        ),
    ),
    Section(
        "calibration",
        "Fit of TDGL coefficients to the DEM band amplitude history.",
        (
            Key(
                "fit",
                "list[str]",
                "Coefficients to fit (the others are taken from theory).",
                default=["sigma_c", "D", "beta_bar"],
                choices=("sigma_c", "D", "beta_bar", "gamma_bar"),
                min_items=1,
            ),
            Key(
                "modes",
                "int",
                "Density modes c_1..c_M of the DEM fitted (the band mode and its neighbours).",
                default=4,
                low=1,
            ),
            Key(
                "fit_initial",
                "bool",
                "Also fit the initial envelope (else demodulated from the first DEM time).",
                default=True,
            ),
            Key(
                "prior_width",
                "float",
                "Width of the Gaussian prior about the theory values, relative to each value: "
                "a fitted coefficient is kept only if the data shrink its profile-likelihood "
                "interval to at most half the prior's (else it stays at the theory value).",
                default=1.0,
                low=0.0,
                low_open=True,
            ),
            Key(
                "start_tau",
                "float",
                "First DEM time of the fit: a seeded layer is not the critical eigenvector, "
                "its other (sound-like) components decay in a fast transient the amplitude "
                "equation does not describe; later rates are also reported from this time.",
                default=0.0,
                low=0.0,
            ),
        ),
    ),
    Section(
        "hydro",
        "The 1D nonlinear hydrodynamics of the layering mode (shearband.theory.hydro1d, Eqs. "
        "hy1-hy4 without x dependence) as a third model beside the DEM and the TDGL: started "
        "from the DEM's seeded band, run to the DEM's end, compared without fitted factors.",
        (
            Key(
                "closures",
                "list[str]",
                "Closures of the runs: 'paper' (Table I and Eq. (chi) as printed), 'enskog' "
                "(Enskog dissipation), 'measured' (the DEM's pressure, viscosity and cooling of "
                "theory.rheology; left out when the scene names no rheology file); an empty "
                "list runs no hydrodynamics.",
                default=["paper", "enskog", "measured"],
                choices=("paper", "enskog", "measured"),
            ),
            Key(
                "grid",
                "int",
                "Cells of the periodic zeta grid [-1, 1) (spectral derivatives); the profiles "
                "are compared at the DEM's points by trigonometric interpolation.",
                default=32,
                low=8,
                high=512,
            ),
            Key(
                "points",
                "int",
                "Stored times, evenly spaced in tau from 0 to the DEM's end (the compare "
                "times are stored too).",
                default=121,
                low=2,
                high=100000,
            ),
        ),
    ),
    Section(
        "outputs",
        "What the run produces.",
        (
            Key(
                "figures",
                "list[str]",
                "Figures (PNG).",
                default=list(FIGURE_NAMES),
                choices=FIGURE_NAMES,
            ),
            Key("report", "bool", "Write report.md and report.json.", default=True),
            Key(
                "movie",
                "bool",
                "Also write figures/movie.gif: the DEM particles and the x-averaged density "
                "beside the TDGL's at every snapshot time (matplotlib animation through Pillow).",
                default=False,
            ),
            Key("dpi", "int", "Figure resolution.", default=110, low=30, high=600),
        ),
    ),
)


def section(name: str) -> Section:
    """The schema section called ``name`` (``KeyError`` if undeclared)."""
    for s in SCHEMA:
        if s.name == name:
            return s
    raise KeyError(name)


def _format_default(k: Key) -> str:
    if k.default is REQUIRED:
        return "(none)" if k.nullable else "**required**"
    if k.default is None:
        return "(not set)"
    if isinstance(k.default, bool):
        return "true" if k.default else "false"
    if isinstance(k.default, str):
        return f'"{k.default}"'
    if isinstance(k.default, list):
        return "[" + ", ".join(f'"{v}"' if isinstance(v, str) else f"{v}" for v in k.default) + "]"
    return f"{k.default}"


def scene_reference() -> str:
    """The scene-file reference as Markdown, generated from :data:`SCHEMA`.

    Returns
    -------
    str
        One table per section with key, type, default, valid range and meaning.

    Examples
    --------
    >>> text = scene_reference()
    >>> "[dem]" in text and "area_fraction" in text
    True
    """
    out = [
        "# Scene file reference",
        "",
        "A scene is a TOML file; unknown keys, wrong types, missing required values and",
        "values outside the valid range are errors naming the key and the file.",
        "",
    ]
    for s in SCHEMA:
        out += [f"## [{s.name}]", "", s.doc, ""]
        out += ["| key | type | default | valid | meaning |", "| --- | --- | --- | --- | --- |"]
        for k in s.keys:
            out.append(
                f"| `{k.name}` | {k.type} | {_format_default(k)} | {k.range_text()} | {k.doc} |"
            )
        out.append("")
    return "\n".join(out)
