"""The configuration of a DEM run: every parameter once, validated, frozen.

:class:`SimulationConfig` holds the 14 parameters of :class:`shearband.dem.Simulation` (box,
contact law, time step, initial state, numerics); the simulation, its checkpoints and the
``/parameters`` of its trajectory are all made from it (:meth:`SimulationConfig.to_dict`,
:meth:`SimulationConfig.from_dict`, :meth:`SimulationConfig.parameters`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from .. import __version__, units
from ..params import ContactLaw, ShearBox, check_range
from .initial import DEFAULT_NOISE
from .kernels import cell_grid_size

__all__ = [
    "DEFAULT_CORRECTOR",
    "DEFAULT_OVERLAP_BOUND",
    "DEFAULT_REORDER_EVERY",
    "DEFAULT_SKIN",
    "INITIAL_STATES",
    "SimulationConfig",
    "check_int",
]

#: Default Verlet skin (units ``d``): list cutoff ``1 + skin``.
DEFAULT_SKIN: float = 0.3
#: Default interval (steps) of the memory-locality reordering.
DEFAULT_REORDER_EVERY: int = 2000
#: Blow-up bound on the overlap (units ``d``).  A head-on collision at the largest
#: relative speed of the sheared box (``2 U`` = 4 in ``U/2``) with the paper's contact law
#: overlaps by ``~ 4 t_c / pi ~ 0.06 d``; an overlap of a quarter diameter means the time
#: step or the state is broken.
DEFAULT_OVERLAP_BOUND: float = 0.25
#: Dashpot predictor-corrector on by default (see :class:`SimulationConfig`).
DEFAULT_CORRECTOR: bool = True
#: Initial states a user can ask for ("given" marks a state set by ``from_state``).
INITIAL_STATES: tuple[str, ...] = ("random", "seeded")
#: Largest seed of a DEM run: seeds are stored as 64-bit integers in the trajectory.
MAX_SEED = 2**63 - 1


def check_int(name: str, value: object, low: int, high: int | None = None) -> int:
    """``value`` as an int in ``[low, high]``, or an error naming ``name`` and the range.

    Parameters
    ----------
    name : str
        The parameter's name, for the error message.
    value : object
        An int (or an integral float).
    low : int
        Smallest valid value.
    high : int, optional
        Largest valid value (default: no upper bound).

    Returns
    -------
    int

    Raises
    ------
    TypeError
        If ``value`` is not an integer.
    ValueError
        If it is outside ``[low, high]``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise TypeError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if v < low or (high is not None and v > high):
        hi = "inf)" if high is None else f"{high}]"
        raise ValueError(f"{name} = {v} is outside the valid range [{low}, {hi}")
    return v


def max_threads() -> int:
    """The largest thread count numba offers here."""
    import numba

    return int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]  # set at import


@dataclass(frozen=True)
class SimulationConfig:
    r"""Every parameter of a DEM run (paper Sec. III A), validated on construction.

    Parameters
    ----------
    box : ShearBox
        Number of disks and box side (``L`` in ``d``).
    contact : ContactLaw
        Normal contact law (paper units; default: the paper's :math:`k_n = 500 m U^2/d^2`,
        :math:`\eta_n = 1 m U/d`, ``e = 0.905``).
    dt : float, optional
        Time step in :math:`2d/U`; default :math:`t_c / 20`; must satisfy :math:`0 < dt \le t_c/10`.
    seed : int
        Seed of the initial state (bit-reproducible for a given seed), >= 0.
    initial : {"random", "seeded", "given"}
        ``"random"``: uniformly random non-overlapping positions (the paper's start);
        ``"seeded"``: positions drawn from :math:`\nu(y) = \nu_0 [1 + a \cos(2 \pi m (y - L/2)/L)]`
        (:mod:`shearband.dem.initial`); ``"given"``: a state handed to
        :meth:`shearband.dem.Simulation.from_state`.
    seed_amplitude : float
        ``a`` of the seeded profile, in :math:`(-1, 1)`; must be 0 for ``"random"``.
    seed_mode : int
        ``m`` of the seeded profile, in :math:`[1, L/4]`.
    noise : float
        Standard deviation of the initial velocity noise per component (units :math:`U/2`).
    threads : int
        Number of threads (1: the serial kernel); results are bit-identical for any count.
    skin : float
        Verlet skin (units ``d``), in ``(0, 1]`` and small enough for 3 cells per side.
    reorder_every : int
        Steps between memory-locality reorderings (0: never).
    shear_velocity : float
        Speed of the upper Lees-Edwards image in :math:`U/2` (default
        :data:`shearband.units.SHEAR_VELOCITY` = 2, i.e. ``U``; 0 gives a plain periodic
        box, used for tests).
    overlap_bound : float
        Blow-up bound on the overlap (units ``d``), in ``(0, 1)``.
    corrector : bool
        Evaluate the dashpot twice per step, the second time with the velocities predicted
        from the first pass's forces (docs/dem.md: the collision loss error drops from
        +1.0 % to -0.1 % at :math:`t_c/20` for about 10 % more run time).

    Raises
    ------
    ValueError, TypeError
        For any invalid parameter (naming it, its value and the valid range).
    """

    box: ShearBox
    contact: ContactLaw = field(default_factory=ContactLaw)
    dt: float = None  # type: ignore[assignment]  # None -> t_c / 20 in __post_init__
    seed: int = 0
    initial: str = "random"
    seed_amplitude: float = 0.0
    seed_mode: int = 1
    noise: float = DEFAULT_NOISE
    threads: int = 1
    skin: float = DEFAULT_SKIN
    reorder_every: int = DEFAULT_REORDER_EVERY
    shear_velocity: float = units.SHEAR_VELOCITY
    overlap_bound: float = DEFAULT_OVERLAP_BOUND
    corrector: bool = DEFAULT_CORRECTOR

    def __post_init__(self) -> None:
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        box = self.box
        if not isinstance(box, ShearBox):
            raise TypeError(f"box must be a ShearBox, got {box!r}")
        contact = ContactLaw() if self.contact is None else self.contact
        if not isinstance(contact, ContactLaw):
            raise TypeError(f"contact must be a ContactLaw, got {contact!r}")
        put("contact", contact)
        put(
            "dt",
            contact.default_time_step() if self.dt is None else contact.check_time_step(self.dt),
        )
        put("seed", check_int("seed", self.seed, 0, MAX_SEED))
        if self.initial not in (*INITIAL_STATES, "given"):
            raise ValueError(f"initial = {self.initial!r} is not one of 'random', 'seeded'")
        amp = check_range(
            "seed_amplitude", self.seed_amplitude, -1.0, 1.0, low_open=True, high_open=True
        )
        if self.initial == "random" and amp != 0.0:
            raise ValueError(
                f"seed_amplitude = {amp!r} needs initial='seeded' "
                "(the valid range for initial='random' is [0, 0])"
            )
        put("seed_amplitude", amp)
        put(
            "seed_mode", check_int("seed_mode", self.seed_mode, 1, max(1, int(box.box_length // 4)))
        )
        put("noise", check_range("noise", self.noise, 0.0, None))
        threads = 1 if self.threads is None else self.threads
        put("threads", check_int("threads", threads, 1, max_threads()))
        put("skin", check_range("skin", self.skin, 0.0, 1.0, low_open=True))
        if cell_grid_size(box.box_length, 1.0 + self.skin) < 3:
            raise ValueError(
                f"skin = {self.skin!r} is too large for box_length = {box.box_length!r}: the "
                f"valid range is (0, {box.box_length / 3 - 1:.4g}] (the cell list needs 3 cells "
                "of side 1 + skin)"
            )
        put("reorder_every", check_int("reorder_every", self.reorder_every, 0))
        put("shear_velocity", check_range("shear_velocity", self.shear_velocity, 0.0, None))
        bound = check_range(
            "overlap_bound", self.overlap_bound, 0.0, 1.0, low_open=True, high_open=True
        )
        put("overlap_bound", bound)
        if not isinstance(self.corrector, (bool, np.bool_)):
            raise TypeError(f"corrector = {self.corrector!r} must be True or False")
        put("corrector", bool(self.corrector))

    def replace(self, **changes: Any) -> SimulationConfig:
        """A validated copy with some parameters changed (e.g. ``threads``)."""
        return dataclasses.replace(self, **changes)

    # -- files ----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The parameters as plain values (what a checkpoint stores)."""
        c = self.contact
        return {
            "n": self.box.n,
            "box_length": self.box.box_length,
            "k_n": c.k_n,
            "eta_n": c.eta_n,
            "mass": c.mass,
            "dt": self.dt,
            "seed": self.seed,
            "initial": self.initial,
            "seed_amplitude": self.seed_amplitude,
            "seed_mode": self.seed_mode,
            "noise": self.noise,
            "threads": self.threads,
            "skin": self.skin,
            "reorder_every": self.reorder_every,
            "shear_velocity": self.shear_velocity,
            "overlap_bound": self.overlap_bound,
            "corrector": self.corrector,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SimulationConfig:
        """Inverse of :meth:`to_dict` (threads capped at what this machine offers).

        Checkpoints written before the dashpot corrector lack ``corrector``: False.
        """
        return cls(
            ShearBox(int(d["n"]), box_length=d["box_length"]),
            ContactLaw(k_n=d["k_n"], eta_n=d["eta_n"], mass=d["mass"]),
            d["dt"],
            d["seed"],
            d["initial"],
            d["seed_amplitude"],
            d["seed_mode"],
            d["noise"],
            min(int(d["threads"]), max_threads()),
            d["skin"],
            d["reorder_every"],
            d["shear_velocity"],
            d["overlap_bound"],
            d.get("corrector", False),
        )

    #: The keys :meth:`from_mapping` reads beside the box and the contact law.
    RUN_KEYS: ClassVar[tuple[str, ...]] = (
        "dt", "seed", "initial", "seed_amplitude", "seed_mode", "noise", "threads", "skin",
        "reorder_every", "shear_velocity", "overlap_bound", "corrector",
    )  # fmt: skip

    @classmethod
    def from_mapping(cls, m: Mapping[str, Any]) -> SimulationConfig:
        """A config from plain values, the defaults for what ``m`` leaves out.

        Parameters
        ----------
        m : mapping
            ``n`` and exactly one of ``box_length`` (``d``) and ``area_fraction`` (the box);
            ``k_n`` and ``eta_n`` (with ``mass``; :class:`~shearband.params.ContactLaw`
            units) or ``restitution`` (the paper's spring), or neither (the paper's law);
            any of :attr:`RUN_KEYS` (as in the class).  :meth:`to_dict` gives such a
            mapping; a scene's ``[dem]`` values are one.

        Raises
        ------
        ValueError
            For a key that is not a parameter (naming it and the valid keys), and for any
            invalid value.
        """
        box_keys = ("n", "box_length", "area_fraction")
        law_keys = ("k_n", "eta_n", "mass", "restitution")
        unknown = sorted(set(m) - {*box_keys, *law_keys, *cls.RUN_KEYS})
        if unknown:
            valid = ", ".join((*box_keys, *law_keys, *cls.RUN_KEYS))
            raise ValueError(f"{', '.join(unknown)}: not a DEM parameter (valid: {valid})")
        if "n" not in m:
            raise ValueError("n (the number of disks) is missing")
        box = ShearBox(m["n"], box_length=m.get("box_length"), area_fraction=m.get("area_fraction"))
        if "restitution" in m:
            if {"k_n", "eta_n", "mass"} & set(m):
                raise ValueError("give either restitution or k_n, eta_n (and mass), not both")
            contact = ContactLaw.from_restitution(m["restitution"])
        elif "k_n" in m or "eta_n" in m:
            contact = ContactLaw(k_n=m["k_n"], eta_n=m["eta_n"], mass=m.get("mass", 1.0))
        else:
            contact = ContactLaw()
        return cls(box, contact, **{k: m[k] for k in cls.RUN_KEYS if k in m})

    def parameters(self) -> dict[str, Any]:
        """The parameters with the derived ones, as stored in a trajectory's ``/parameters``."""
        c = self.contact
        return {
            "n": self.box.n,
            "box_length": self.box.box_length,
            "area_fraction": self.box.area_fraction,
            "eps": self.box.eps,
            "k_n": c.k_n,
            "eta_n": c.eta_n,
            "mass": c.mass,
            "restitution": c.restitution,
            "contact_time": c.contact_time,
            "dt": self.dt,
            "seed": self.seed,
            "shear_velocity": self.shear_velocity,
            "initial": self.initial,
            "seed_amplitude": self.seed_amplitude,
            "seed_mode": self.seed_mode,
            "noise": self.noise,
            "skin": self.skin,
            "reorder_every": self.reorder_every,
            "overlap_bound": self.overlap_bound,
            "corrector": self.corrector,
            "shearband_version": __version__,
        }
