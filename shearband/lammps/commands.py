"""``shearband export-lammps SCENE --out in.shear``: the scene's DEM as a LAMMPS deck."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ..cli_types import add_command


def _cmd_export(args: argparse.Namespace) -> int:
    from ..dem import Simulation
    from ..io import check_output
    from ..scenes import load_scene
    from ..units import t_from_tau
    from .deck import DATA_NAME, INPUT_NAME, write_deck

    if args.dump_every < 0:
        raise ValueError(f"--dump-every {args.dump_every} is outside the valid range [0, inf)")
    out = Path(args.out)
    if out.name != INPUT_NAME and out.suffix:
        raise ValueError(f"--out {args.out!r}: give a directory or a path ending in {INPUT_NAME}")
    directory = out.parent if out.name == INPUT_NAME else out
    check_output(directory, option="--out", directory=True)
    for name in (INPUT_NAME, DATA_NAME):
        check_output(directory / name, force=args.force, option="--out")
    scene = load_scene(args.scene)
    box, contact, dt = scene.box(), scene.contact_law(), scene.time_step()
    dem = scene.dem
    seeded = dem.initial == "seeded"
    sim = Simulation(
        box,
        contact,
        dt,
        seed=dem.seed,
        initial=dem.initial,
        seed_amplitude=dem.seed_amplitude if seeded else 0.0,
        seed_mode=dem.seed_mode,
    )
    start = sim.frame()
    assert start.velocities is not None  # a DEM frame always has them
    steps = t_from_tau(scene.until_tau(), box.eps) / dt
    if not steps <= MAX_STEPS:
        raise ValueError(
            f"dem.until_tau = {scene.until_tau():g} of scene {args.scene} is {steps:.3g} DEM "
            f"steps of dt = {dt:.4g}, more than the {MAX_STEPS} a LAMMPS run counts"
        )
    n_steps = int(round(steps))
    dump_every = args.dump_every or max(1, n_steps // 100)
    deck = write_deck(
        directory,
        box,
        contact,
        start.positions,
        start.velocities,
        dt=dt,
        n_steps=n_steps,
        dump_every=dump_every,
        offset=start.offset,
    )
    dump = "" if deck.dump_path is None else f" to {deck.dump_path.name}"
    print(
        f"wrote {deck.input_path} and {deck.data_path}: N = {box.n}, L = {box.box_length:.6g} d, "
        f"e = {contact.restitution:.6f}, dt = {dt:.6g}, {n_steps} steps "
        f"(tau = {scene.until_tau():g}), dump every {dump_every} steps{dump}"
    )
    print(f"run it with: cd {directory} && mpirun -np 4 lmp -in {INPUT_NAME}")
    return 0


#: Most steps a LAMMPS ``run`` counts (its step counter is a signed 64-bit ``bigint``).
MAX_STEPS = 2**63 - 1


_EXPORT_LAMMPS_TEXT = """write a LAMMPS input deck running a scene's DEM

Write in.shear and data.shear that run the scene's DEM (same initial state, contact law and
Lees-Edwards shear) in LAMMPS; read the dump back with `shearband coarse DIR/dump.lammpstrj`.
"""


def register(subparsers: Any) -> None:
    """Add ``shearband export-lammps``."""
    p = add_command(subparsers, "export-lammps", _EXPORT_LAMMPS_TEXT)
    p.add_argument("scene", help="packaged scene name or scene file")
    p.add_argument("--out", default="lammps/in.shear", help="deck path or directory")
    p.add_argument("--dump-every", type=int, default=0, help="dump interval in steps")
    p.add_argument("--force", action="store_true", help="replace an existing deck")
    p.set_defaults(func=_cmd_export)
