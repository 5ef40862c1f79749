"""Shared helpers of the figure functions: Agg backend, array coercion, atomic saving."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_output


def pyplot() -> Any:
    """``matplotlib.pyplot`` on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def as_array(field: Any) -> np.ndarray:
    """Data of a py-pde field (``.data``) or an array-like, as an ndarray."""
    data = getattr(field, "data", field)
    return np.asarray(data)


def save(fig: Any, path: str | Path, dpi: int = 110) -> Path:
    """Save ``fig`` as PNG to ``path`` atomically (:func:`shearband.io.atomic_output`), close it."""
    path = Path(path)
    try:
        with atomic_output(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight")
    finally:
        pyplot().close(fig)
    return path
