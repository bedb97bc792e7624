"""What the moving loads of a cell of several bays cost, estimated before they are computed.

The matrices of :mod:`.cell_moving_load` are sums over the ``K`` nodes of one wavenumber rule.  Per node
and separation, the rule's bisection evaluates the checked harmonics near the node and the assembly every
harmonic at its interval's Chebyshev points and the near ones at the node: about ``2M+1`` each; each node
also costs its ``n x n`` Bloch matrix; each interval of 2,048 nodes adds a far-far product of
``(2M+1)^2 12 n`` multiply-adds per separation (:mod:`.far_harmonics`); the system of ``W 2M`` unknowns
(``W`` wheels) is then LU-factorised.  ``K`` grows about as the harmonics per bay to the power 1.14 and as
``n^0.41`` with the bays; separations other than 0 need the nodes that follow ``exp(i g' d)`` out to the
cross-wheel reach, most of them shared with the harmonics' own.  Memory is the larger of the rule's
bisection (the entries of its panels' windows) and the system matrix, into which the blocks are integrated,
with an interval's work.  The constants were fitted to ``python benchmarks/track.py --cells 1 2 5 10 20
--cell-harmonics 20``, ``--cells 1 2 --cell-harmonics 120``, ``--cells 10 --cell-harmonics 120`` (one and
four wheels), ``--cells 10 --cell-harmonics 30`` and ``--cells 2 5 10 --cell-wheels 4`` on a 2-core machine
(``docs/track.md``): time (the build with its LU) and peak memory are within a factor of 2.5 of those runs
(time 0.60-1.42, memory 0.68-1.61).  Pure Python: the scenario check calls it.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

__all__ = ["CellCost", "cell_cost"]

#: Seconds per node, harmonic and separation (the factors and sums of the rule and the assembly), per node,
#: per node and n^2 (the Bloch matrix), and per complex multiply-add of the intervals' far-far products
#: (a least-squares fit of the relative errors to the runs named above).
ASSEMBLY_S = 2.9e-8
NODE_S = 3.6e-5
BLOCH_S = 1.4e-6
FAR_S = 5.1e-11
#: Chebyshev points of an interval (components.cell_moving_load._POINTS).
POINTS = 12
#: Nodes of the rule: this many times the harmonics per bay^1.14 times bays^0.41.
NODES_PER_HARMONIC = 155.0
NODES_HARMONICS_EXPONENT = 1.14
NODES_BAYS_EXPONENT = 0.41
#: Nodes per oscillation of exp(i g' d) over the cross-wheel reach (separations other than 0); the rule
#: takes the larger of these and the harmonics' nodes, and this share of the smaller.
NODES_PER_OSCILLATION = 17.5
OVERLAP = 0.2
#: The assembly's intervals (components.cell_moving_load): at most this many nodes, about this many near
#: harmonics plus 8 per bay; the memory of an interval fitted as this many arrays of its nodes by the
#: harmonics (an allowance for its temporaries) and by the near ones.
INTERVAL_NODES = 2048
NEAR_HARMONICS = 64
INTERVAL_ARRAYS = 5
NEAR_ARRAYS = 4
#: The rule's bisection holds about this many levels' integrals of the entries of the panels' windows at once.
RULE_LEVELS_HELD = 3.0
#: Seconds per cubed unknown of the system's LU factorisation.
LU_S = 2.3e-11
_STRIDE_BAYS = 2
_STRIDE = 3
_GL_ORDER = 8
_CROSS_HARMONICS = 120  # of components.cell_moving_load
_WINDOW = 16  # bay harmonics each side of a panel's window (components.cell_moving_load)


class CellCost(NamedTuple):
    """The estimated time [s] and peak memory [bytes] of a cell's moving-load matrices and their system's LU."""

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
    own = NODES_PER_HARMONIC * (M / n) ** NODES_HARMONICS_EXPONENT * n**NODES_BAYS_EXPONENT
    cross = NODES_PER_OSCILLATION * reach * far / (2 * math.pi)
    nodes = max(own, cross) + OVERLAP * min(own, cross)
    stride = max(1, min(n // _STRIDE_BAYS, _STRIDE))
    intervals = max(1.0, nodes / INTERVAL_NODES)
    seconds = (nodes * (ASSEMBLY_S * nh * len(seps) + NODE_S + BLOCH_S * n**2)
               + FAR_S * intervals * nh**2 * len(seps) * POINTS * n)
    wheels = len(offsets_m)
    system = wheels * 2 * M
    seconds += LU_S * system**3
    interval = min(nodes, INTERVAL_NODES)
    near = min(nh, NEAR_HARMONICS + 8 * n)
    window = min(nh, 2 * _WINDOW * n + 3)  # the harmonics a panel of the rule checks
    checked = window // stride + 1
    proxies = 2 * checked * len(seps) + checked
    rule = 16.0 * RULE_LEVELS_HELD * nodes / _GL_ORDER * proxies
    work = 16.0 * interval * (INTERVAL_ARRAYS * nh + NEAR_ARRAYS * near * n)
    # The rule first; then the system matrix, into which the assembly integrates the blocks, factorised in
    # place (components.interaction).
    memory = max(rule, 16.0 * system**2 + work)
    return CellCost(float(seconds), float(memory))
