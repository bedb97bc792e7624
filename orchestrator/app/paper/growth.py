"""Roughness-growth runs for the figures of Sec. 4 of Sheng et al. (2006).

Each run is a real co-simulation (the orchestrator's master with the
in-process slave backend) of a scenario written as TOML into the figure's
work directory; the figures read its ``results.nc``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from railrough.components.config.parameters import apply_dotted
from railrough.components.config.scenario import toml_text
from railrough.components.track.model import TrackModel
from railrough.components.track.receptance import rail_receptance

from ..runner import run

PASSAGES = 100_000
BLOCK = 10_000


def scenario_text(settings: dict[str, Any]) -> str:
    """TOML of dotted keys, e.g. ``{"operation.speed_m_s": 20.0, "run.traffic.mix": [{"share": 1.0}]}``."""
    return toml_text(apply_dotted({}, settings))


#: The paper's own contact (Hertz and Carter, Sec. 3.1): its growth figures' unless a figure sets another.
PAPER_CONTACT = {"contact.model": "carter"}


def grow(work: Path, name: str, settings: dict[str, Any], passages: int = PASSAGES,
         block: int = BLOCK):
    """Run one growth scenario in ``work/name`` and return its results as an xarray Dataset."""
    # xarray/netCDF4, loaded when results are read or written
    import xarray as xr

    out = Path(work) / name
    out.mkdir(parents=True, exist_ok=True)
    scenario = out / "scenario.toml"
    settings = {**PAPER_CONTACT, **settings}
    scenario.write_text(scenario_text({**settings, "run.passages": passages, "run.block": block}))
    run(scenario, out, backend="local", quiet=False, plots=False)  # each run shows its phases and blocks
    with xr.open_dataset(out / "results.nc") as ds:
        return ds.load()


def final_spectrum(ds) -> tuple[np.ndarray, np.ndarray]:
    """Wavenumbers [rad/m, the paper's] and levels [dB re 1 um] of the harmonics after the last block (levels not
    NaN); the results give the harmonics in cycles per metre."""
    lev = ds["spectrum_level"].values[-1]
    k = 2.0 * np.pi * ds["harmonic"].values
    ok = np.isfinite(lev)
    return k[ok], lev[ok]


def pinned_pinned_Hz(params) -> float:
    """First pinned-pinned frequency: the mid-span receptance peak between 800 Hz and 1.4 kHz."""
    model = TrackModel.from_parameters(params)
    f = np.linspace(800.0, 1400.0, 1201)
    h = np.abs(rail_receptance(model, 2 * np.pi * f, 0.5 * model.spacing))
    return float(f[np.argmax(h)])
