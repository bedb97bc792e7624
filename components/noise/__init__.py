"""Rolling noise from the roughness: wheel roughness spectra, the contact filter, the combined and effective
roughness, and a track noise indicator (:mod:`.indicator`, whose names the package holds).

It may import :mod:`railrough.components.roughness`, :mod:`railrough.components.config` and
:mod:`railrough.components.data`.
"""

from .indicator import (WHEEL_TYPES, WheelRoughness, a_weighting_dB, cnossos_contact_filter, combined_level,
                        effective_level, energy_sum, excited_frequency, frequency_band, levels_for_bands,
                        track_noise_indicator, wheel_roughness)

__all__ = ["WHEEL_TYPES", "WheelRoughness", "wheel_roughness", "levels_for_bands", "energy_sum", "combined_level",
           "effective_level", "excited_frequency", "frequency_band", "a_weighting_dB", "track_noise_indicator",
           "cnossos_contact_filter"]
