"""Wheel/rail contact mechanics and frictional-work wear (paper section 3).

Modules
-------
elastic      contact modulus of the wheel/rail pair
hertz        Hertz line contact (2D) and contact ellipse (3D)
nonhertz     2D normal contact on a rough profile (half-plane influence functions)
chebyshev2d  the 2D steady rolling contact on one patch of any smooth profile, in the continuum
steady2d     the 2D steady rolling contact on panels: the patches in pieces
carter       Carter's closed-form 2D steady rolling contact
transient2d  Kalker's transient 2D rolling contact on a rail-fixed grid
kalker       Kalker's creepage coefficients C11, C22, C23 (table)
fastsim      Kalker's FASTSIM on the Hertz ellipse, batched
fastsim_profile  FASTSIM on the profile's patch: the simplified theory's normal contact on the rail under the wheel
wear         one-passage rail wear (Eq. 1/2 of Sheng et al. 2006): ``passage_wear``; the contact's own
             response per harmonic, ``wear_relaxation``
filter       the contact filter per wavelength band (DPRS, 2D non-Hertzian, linearised half-space)
"""

from .wear import MODELS, fastsim_wear_rate_map, passage_wear, steady_contact

__all__ = ["MODELS", "passage_wear", "fastsim_wear_rate_map", "steady_contact"]
