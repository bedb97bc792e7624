"""Elastic constants of the wheel/rail pair for contact mechanics.

Both bodies are taken of the same material (the rail's E and G of Table 1,
DESIGN.md section 2), so the contact is quasi-identical: normal and
tangential problems uncouple (Johnson, *Contact Mechanics*, 1985, section 5.3;
Kalker, *Three-dimensional elastic bodies in rolling contact*, 1990, section 1.5).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Elastic", "elastic_from_params"]


@dataclass(frozen=True)
class Elastic:
    """Elastic constants of two identical bodies in contact.

    Attributes
    ----------
    shear_modulus_Pa : float
        G of both bodies.
    poisson_ratio : float
        nu of both bodies.
    """

    shear_modulus_Pa: float
    poisson_ratio: float

    def __post_init__(self):
        if not self.shear_modulus_Pa > 0.0:
            raise ValueError(f"shear_modulus_Pa = {self.shear_modulus_Pa!r}: must be > 0")
        if not 0.0 <= self.poisson_ratio < 0.5:
            raise ValueError(f"poisson_ratio = {self.poisson_ratio!r}: allowed range [0, 0.5)")

    @property
    def e_star(self) -> float:
        """Contact modulus E* [Pa], ``1/E* = 2 (1 - nu^2)/E = (1 - nu)/G``.

        Johnson (1985), eq. (4.22) with equal bodies; E = 2G(1 + nu).
        """
        return self.shear_modulus_Pa / (1.0 - self.poisson_ratio)


def elastic_from_params(params) -> Elastic:
    """The contact elastic constants of a :class:`~railrough.components.config.parameters.Parameters` set.

    G is the rail's shear modulus and nu is ``params.poisson_ratio``
    (E/(2G) - 1 = 0.296 for Table 1 unless a scenario sets it).
    """
    return Elastic(float(params.rail.shear_modulus_Pa), float(params.poisson_ratio))
