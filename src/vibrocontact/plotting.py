"""Small plotting helpers shared by the chapters (matplotlib; no state, return the axes)."""
from __future__ import annotations

import numpy as np


def convergence_axes(ax, steps, errors, *, label: str, order: float | None = None,
                     reference_order: int | None = 2, xlabel: str = r"time step $\Delta t$"):
    """Log-log error against step size, with the fitted order in the legend and a reference slope."""
    steps, errors = np.asarray(steps, float), np.asarray(errors, float)
    text = label if order is None else f"{label} (order {order:.2f})"
    ax.loglog(steps, errors, "o-", label=text)
    if reference_order is not None:
        ref = errors[-1] * (steps / steps[-1]) ** reference_order
        ax.loglog(steps, ref, "k:", lw=1, label=rf"slope {reference_order}")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("error")
    ax.legend()
    return ax


def history_axes(ax, t, computed, exact=None, *, ylabel: str, xlabel: str = "time $t$",
                 label: str = "integrate", exact_label: str = "exact"):
    """A time history with its exact solution dashed on top."""
    ax.plot(t, computed, lw=1.5, label=label)
    if exact is not None:
        ax.plot(t, exact, "k--", lw=1, label=exact_label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend()
    return ax
