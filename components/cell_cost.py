"""What the moving loads of a cell of several bays cost, estimated before they are computed.

The matrices of :mod:`.cell_moving_load` are sums over the nodes of one wavenumber rule: each node adds a
product of ``(2M+1) x n`` by ``n x n`` by ``n x (2M+1)`` factors per wheel separation, so the assembly costs
``K n (2M+1)^2`` per separation for ``K`` nodes, and the rule's bisection ``K (2M+1)`` evaluations of the
integrands and ``K (2M+1) n^2`` for the support terms of its proxies.  ``K`` grows with the harmonics per bay and slowly with the bays (about ``n^0.6``); separations
other than 0 add the nodes that follow ``exp(i g' d)`` out to the cross-wheel reach.  The constants were
fitted to ``python benchmarks/track.py --cells 1 2 5 10 20 --cell-harmonics 20``, ``--cells 1 2
--cell-harmonics 120``, ``--cells 10 --cell-harmonics 30`` and ``--cells 2 5 10 --cell-wheels 4`` on a 2-core
machine (``docs/track.md``); the estimate is within a factor of 2.5 of those runs.  Pure Python: the scenario
check calls it.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

__all__ = ["CellCost", "cell_cost"]

#: Seconds per complex multiply-add of the assembly, per support-term product of the rule's proxies, and per
#: integrand evaluation of the rule.
ASSEMBLY_S = 1.77e-10
PROXY_S = 1.4e-9
RULE_S = 4.4e-7
#: Nodes of the rule per harmonic per bay, times bays^0.6.
NODES_PER_HARMONIC = 240.0
NODES_BAYS_EXPONENT = 0.6
#: Nodes per oscillation of exp(i g' d) over the cross-wheel reach (separations other than 0).
NODES_PER_OSCILLATION = 17.5
#: The rule's bisection holds about this many levels' integrals of every proxy entry at once; the assembly
#: about this many arrays of its chunk's factors.
RULE_LEVELS_HELD = 1.7
ASSEMBLY_ARRAYS = 3.6
_CHUNK = 256  # nodes per chunk of the assembly (components.cell_moving_load.separation_blocks)
_GL_ORDER = 8
_CROSS_HARMONICS = 120  # of components.cell_moving_load


class CellCost(NamedTuple):
    """The estimated time [s] and peak memory [bytes] of a cell's moving-load matrices."""

    seconds: float
    memory: float


def cell_cost(bays: int, harmonics: int, length_m: float, offsets_m: Sequence[float] = (0.0,)) -> CellCost:
    """Estimated time [s] and peak memory [bytes] of the moving-load matrices of a cell and of the operator.

    Parameters
    ----------
    bays : int
        Bays of the cell ``n``.
    harmonics : int
        Harmonics ``M`` of the cell's period (``floor(Lc / min_wavelength)``).
    length_m : float
        The cell's length ``Lc`` [m].
    offsets_m : sequence of float
        The wheels' offsets [m]: their distinct separations each cost an assembly.
    """
    n, M = int(bays), int(harmonics)
    nh = 2 * M + 1
    seps = {round(a - b, 9) for a in offsets_m for b in offsets_m}
    far = max(abs(d) for d in seps)
    reach = 2 * math.pi / length_m * (max(M, _CROSS_HARMONICS * n) + 4 * n)
    nodes = NODES_PER_HARMONIC * (M / n) * n**NODES_BAYS_EXPONENT
    nodes += NODES_PER_OSCILLATION * reach * far / (2 * math.pi)
    seconds = (ASSEMBLY_S * nodes * n * nh**2 * len(seps) + PROXY_S * nodes * nh * n**2
               + RULE_S * nodes * nh)
    proxies = (2 * nh - 1) * len(seps) + nh
    wheels = len(offsets_m)
    matrices = 16.0 * (wheels * nh) ** 2 + 2 * 16.0 * (wheels * 2 * M) ** 2
    memory = (RULE_LEVELS_HELD * nodes / _GL_ORDER * proxies + ASSEMBLY_ARRAYS * _CHUNK * nh * n) * 16.0 + matrices
    return CellCost(float(seconds), float(memory))
