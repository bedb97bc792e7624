"""The track's vertical dynamics: the periodically supported Timoshenko rail and the wheels moving on it.

:mod:`.model` holds the rail, pad, sleeper and ballast of Sheng et al. (2006) Table 1; :mod:`.receptance`
their receptances at a fixed point; :mod:`.moving_load` the wavenumber/Floquet response to moving harmonic
loads on a track of equal bays, :mod:`.cell_moving_load` (with :mod:`.far_harmonics`) on a cell of unequal
bays, both by the adaptive panels of :mod:`.quadrature`; :mod:`.lattice` the direct solution of a cell as a
check; :mod:`.interaction` the coupled wheels and track (forces from roughness and parametric excitation),
:mod:`.operator_cache` the factorised systems kept on disk; :mod:`.decay` the track decay rates.  It may
import :mod:`railrough.components.config`, :mod:`railrough.components.roughness` and
:mod:`railrough.components.data`; not the contact, the vehicle or the noise.
"""
