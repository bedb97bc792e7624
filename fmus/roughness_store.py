"""RoughnessStore FMU: the rail profile integrated over blocks of passages.

Inputs ``wear[i]`` (rail wear depth per passage, m) and the contact's own
response to each harmonic ``wear_relaxation_re[n]``, ``wear_relaxation_im[n]``
(integrated implicitly; 0, their start value, integrates explicitly); outputs ``roughness[i]``
(m), ``rms`` (m), ``passages``, one-third-octave ``band_level[b]`` (dB re 1 um)
and harmonic ``spectrum_level[n]`` (dB re 1 um).  A step of ``h`` passages
applies :func:`railrough.components.roughness.integrate_block`.  The profile's
period is ``cell.bays`` (structural) times ``sleeper.spacing_m``: one bay, or a
cell of several (the calculated parameter ``period``, m).

The bands are named by their EN 15610 nominal wavelength: the calculated
parameter ``band_wavelength[b]`` (m) and every band variable's description
(``band_level[3]``: the 40 cm band).  A level is NaN where it is not a number
(a band holding no harmonic of the grid, or no roughness; FMI 2 reals may be
NaN), ``band_limit[b]`` is NaN where ISO 3095 gives no limit.
"""

from __future__ import annotations

import numpy as np

from ..components import roughness as rg

from ._base import RailroughSlave

__all__ = ["RoughnessStore"]


class RoughnessStore(RailroughSlave):
    """The profile and the passages so far (its state)."""

    description = "Rail roughness store: roughness -= h * wear per block of h passages, mean removed"
    MODEL = "RoughnessStore"
    #: Bands j (centre 10^(j/10) 1/m) of the band_level outputs (structural).
    BAND_FIRST: int = 2
    BAND_LAST: int = 27

    def define(self) -> None:
        self.declared_parameter("sleeper.spacing_m")
        self.declared_parameter("numerics.grid_points", self.GRID_POINTS // self.BAYS)
        self.declared_parameter("cell.bays", self.BAYS)
        for key in ("kind", "file", "seed", "level_offset_dB"):
            self.declared_parameter(f"run.initial.{key}")
        self.bands = np.arange(self.BAND_FIRST, self.BAND_LAST + 1)
        for name, arr in self.declare_signals().items():
            if arr is not None:
                setattr(self, name, arr)  # self.wear, self.roughness, self.band_level, ...
        self.state = None

    def counts(self) -> dict[str, int]:
        return {**super().counts(), "b": self.BAND_LAST - self.BAND_FIRST + 1}

    def describe_element(self, signal, index) -> str:
        text = super().describe_element(signal, index)
        if signal.shape != "band":
            return text
        return text.replace(f"band {index[0] + 1} of the grid", f"the {self._band_name(index[0])}") + (
            " (NaN: no harmonic of the grid in the band, or no roughness)" if signal.name == "band_level" else "")

    def _band_name(self, b: int) -> str:
        j = int(self.bands[b])
        return f"{rg.nominal_wavelength_cm(j):g} cm band (j = {j}, centre 10^({j}/10) 1/m)"

    def initialise(self) -> None:
        p = self._params
        self.check_structure()
        self.check_declared()
        length = self.BAYS * p["sleeper.spacing_m"]  # the period: one bay, or a cell of several
        profile = rg.initial_roughness(
            p["initial.kind"], self.GRID_POINTS, length, file=p["initial.file"] or None,
            seed=p["initial.seed"], level_offset_dB=p["initial.level_offset_dB"])
        self.state = rg.RoughnessState(profile, length)
        self._fixed_outputs()

    def _fixed_outputs(self) -> None:
        self.band_centre[:] = rg.band_centre(self.bands)
        self.band_wavelength[:] = rg.nominal_wavelength_cm(self.bands) / 100.0
        self.band_limit[:] = rg.iso3095_limit_for_bands(self.bands)
        self.wavenumber[:] = np.arange(1, self.GRID_POINTS // 2 + 1) / self.state.length_m
        self._scalars["period"] = self.state.length_m

    def compute(self) -> None:
        s = self.state
        self.roughness[:] = s.profile
        self._scalars["rms"] = rg.rms(s.profile)
        self._scalars["passages"] = s.passages
        spectrum = rg.harmonic_spectrum(s.profile, s.length_m)
        self.band_level[:] = rg.band_levels(s.profile, s.length_m, self.bands, spectrum,
                                            shortest_m=float(self._scalars["shortest_wavelength"])).level_dB
        self.spectrum_level[:] = spectrum.level_dB

    def advance(self, time: float, passages: float) -> None:
        relaxation = self.wear_relaxation_re + 1j * self.wear_relaxation_im
        profile = self.state.advance(self.wear, passages, relaxation if relaxation.any() else None)
        peak = float(np.max(np.abs(profile)))
        if peak > rg.MAX_HEIGHT_M:  # the run stops here: the profile is no rail anymore
            raise ValueError(f"the block of {passages:g} passages from passage {time:g} left a profile of "
                             f"{peak * 1e3:.3g} mm, beyond {rg.MAX_HEIGHT_M * 1e3:g} mm: shorter blocks "
                             "(run.block, run.adaptive) or less wear")

    def internal_state(self):
        return {"state": None if self.state is None else self.state.to_dict()}

    def restore_internal_state(self, data) -> None:
        self.state = None if data["state"] is None else rg.RoughnessState.from_dict(data["state"])
        if self.state is not None:
            self._fixed_outputs()
