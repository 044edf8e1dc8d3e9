"""The runout of a collapsed granular column: Lube, Huppert, Sparks & Hallworth (J. Fluid
Mech. 508, 2004), axisymmetric columns of sand and other dry granular materials on a rough
floor, a column of radius r0 and height h0 (aspect ratio a = h0/r0) spreading to r_inf:

    (r_inf - r0)/r0 = 1.24 a      for a < 1.7,
                      1.6 a^(1/2) for a > 1.7.
"""

from __future__ import annotations

import math

__all__ = ["LUBE_SWITCH", "lube_runout"]

#: the aspect ratio where Lube et al.'s two laws meet
LUBE_SWITCH = 1.7


def lube_runout(aspect: float) -> float:
    """(r_inf - r0)/r0 of Lube et al. (2004) for an axisymmetric column of aspect ratio a."""
    return 1.24 * aspect if aspect < LUBE_SWITCH else 1.6 * math.sqrt(aspect)
