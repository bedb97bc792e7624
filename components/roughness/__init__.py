"""The rail's roughness: the profile on the grid and its growth, its spectra and band levels, initial profiles.

:mod:`.profile` holds the profile itself (the grid, a block's growth, the store's state), :mod:`.bands`
what is measured of it (harmonic spectra, one-third-octave band levels, peak-to-valley heights, the ISO 3095
limit), :mod:`.initial` the profiles a run starts from.  The package's names are those of the three
modules.  It may import :mod:`railrough.components.config` and :mod:`railrough.components.data`; the track,
the contact, the vehicle and the noise import it.
"""

from .bands import (LEVEL_FLOOR_DB, PTV_SAMPLES, R0_M, BandLevels, Spectrum, band_centre, band_edges, band_levels,
                    band_of_harmonics, default_bands, harmonic_spectrum, iso3095_limit, iso3095_limit_for_bands,
                    nominal_wavelength_cm, range_peak_to_valley)
from .initial import initial_roughness, random_profile
from .profile import (MAX_HEIGHT_M, RoughnessState, as_profile, grid, integrate_block, profile_from_csv, remove_mean,
                      rms, smooth_profile)

__all__ = ["R0_M", "LEVEL_FLOOR_DB", "Spectrum", "BandLevels", "RoughnessState", "as_profile", "remove_mean",
           "integrate_block", "harmonic_spectrum", "range_peak_to_valley", "band_edges", "band_centre",
           "nominal_wavelength_cm", "band_of_harmonics", "band_levels", "default_bands", "rms", "iso3095_limit",
           "iso3095_limit_for_bands", "smooth_profile", "profile_from_csv", "random_profile", "initial_roughness",
           "grid", "MAX_HEIGHT_M", "PTV_SAMPLES"]
