"""A stand-in for ``components.interaction`` used only while that module does not exist.

It lets the orchestration tests exercise the machinery (algorithms, backends,
checkpoints) with a cheap deterministic roughness -> force map of the same
interface; with the real module present it is never installed.
"""

from __future__ import annotations

import sys
import types
from dataclasses import dataclass

import numpy as np


@dataclass
class _Result:
    force: np.ndarray
    loss_of_contact: bool
    x: np.ndarray


class StandInInteraction:
    def __init__(self, params):
        self.n = params.numerics.grid_points
        self.w = len(params.operation.wheel_offsets_m)
        self.length = params.sleeper.spacing_m
        self.load = params.wheel.static_load_N

    def solve(self, roughness):
        x = np.arange(self.n) * self.length / self.n
        r = np.zeros(self.n) if roughness is None else np.asarray(roughness, float)
        f = self.load * (1 + 0.1 * np.cos(2 * np.pi * x / self.length)
                         + 0.02 * np.sin(2 * np.pi * 7 * x / self.length)) - 1e9 * (r - np.roll(r, 3))
        force = np.vstack([np.roll(f, k) for k in range(self.w)])
        return _Result(force, bool(np.any(force < 0)), x)


def install_if_missing() -> bool:
    """Install the stand-in if ``components.interaction`` cannot be imported; True if installed."""
    try:
        import components.interaction  # noqa: F401
        return False
    except ImportError:
        pass
    import components

    mod = types.ModuleType("components.interaction")
    mod.WheelTrackInteraction = StandInInteraction
    mod.__doc__ = "test stand-in"
    sys.modules["components.interaction"] = mod
    components.interaction = mod
    return True
