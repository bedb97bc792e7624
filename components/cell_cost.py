"""What the moving loads of a cell of several bays cost, estimated before they are computed.

The matrices of :mod:`.cell_moving_load` are sums over the ``K`` nodes of one wavenumber rule.  The
rule's bisection evaluates, per node, the factors of the checked harmonics (every ``n/2``-th, at most
every third) and their support terms, ``(2M+1) n^2 / stride``; the assembly evaluates every harmonic's
factor at every node and, per wheel separation, interval products whose far harmonics are interpolated
(:mod:`.far_harmonics`), so that its cost grows as ``K (2M+1)`` per separation; each node also costs its
``n x n`` Bloch matrix.  ``K`` grows about as the harmonics per bay to the power 1.14 and as ``n^0.41``
with the bays; separations other than 0 add the nodes that follow ``exp(i g' d)`` out to the cross-wheel
reach.  The constants were fitted to ``python benchmarks/track.py --cells 1 2 5 10 20 --cell-harmonics
20``, ``--cells 1 2 --cell-harmonics 120``, ``--cells 10 --cell-harmonics 120``, ``--cells 10
--cell-harmonics 30`` and ``--cells 2 5 10 --cell-wheels 4`` on a 2-core machine (``docs/track.md``): with
the rule's nodes known the time is within a factor of 1.8 of those runs; with the nodes estimated, time
and peak memory are within 2.5.  Pure Python: the scenario check calls it.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

__all__ = ["CellCost", "cell_cost"]

#: Seconds per checked harmonic's support term of the rule (per node, harmonic and n^2), per node, harmonic
#: and separation of the assembly, per node, and per node and n^2 (the Bloch matrix).
PROXY_S = 2.6e-9
ASSEMBLY_S = 2.7e-8
NODE_S = 3.7e-5
BLOCH_S = 1.25e-6
#: Nodes of the rule: this many times the harmonics per bay^1.14 times bays^0.41.
NODES_PER_HARMONIC = 155.0
NODES_HARMONICS_EXPONENT = 1.14
NODES_BAYS_EXPONENT = 0.41
#: Nodes per oscillation of exp(i g' d) over the cross-wheel reach (separations other than 0).
NODES_PER_OSCILLATION = 17.5
#: The assembly's intervals (components.cell_moving_load): at most this many nodes, about this many near
#: harmonics plus 8 per bay, about this many arrays of their nodes by the harmonics and by the near ones.
INTERVAL_NODES = 2048
NEAR_HARMONICS = 64
INTERVAL_ARRAYS = 5
NEAR_ARRAYS = 4
#: The rule's bisection holds about this many levels' integrals of every proxy entry at once.
RULE_LEVELS_HELD = 1.0
_STRIDE_BAYS = 2
_STRIDE = 3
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
    nodes = NODES_PER_HARMONIC * (M / n) ** NODES_HARMONICS_EXPONENT * n**NODES_BAYS_EXPONENT
    nodes += NODES_PER_OSCILLATION * reach * far / (2 * math.pi)
    stride = max(1, min(n // _STRIDE_BAYS, _STRIDE))
    seconds = nodes * (PROXY_S * nh * n**2 / stride + ASSEMBLY_S * nh * len(seps) + NODE_S + BLOCH_S * n**2)
    wheels = len(offsets_m)
    receptances = 16.0 * (wheels * nh) ** 2
    interval = min(nodes, INTERVAL_NODES)
    near = min(nh, NEAR_HARMONICS + 8 * n)
    checked = nh // stride + 1
    proxies = 2 * checked * len(seps) + checked
    work = 16.0 * (RULE_LEVELS_HELD * nodes / _GL_ORDER * proxies
                   + interval * (INTERVAL_ARRAYS * nh + NEAR_ARRAYS * near * n))
    # While built: the work, a block per separation and the receptances; then the receptances and the
    # system matrix factorised in place (components.interaction).
    memory = max(work + 16.0 * len(seps) * nh**2, 16.0 * (wheels * 2 * M) ** 2) + receptances
    return CellCost(float(seconds), float(memory))
