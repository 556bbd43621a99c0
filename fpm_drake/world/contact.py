"""How the simulated bodies touch: Drake's contact properties (point contact and
hydroelastic) and the obstacles' colours."""

from __future__ import annotations

from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    ProximityProperties,
    Rgba,
)
from pydrake.multibody.plant import (
    CoulombFriction,
)

POINT_STIFFNESS = 2e5
"""Point-contact stiffness of the obstacles [N/m], used where hydroelastic
contact falls back to point contact; the robot model's SDFormat files state
the same values for its collision geometry."""


HYDROELASTIC_MODULUS = 5e6
"""Compliant-hydroelastic modulus of the obstacles and the robot [Pa]. Box–box
point contact reduces a flat face pushed on a wall to one corner that jumps
between corners and chatters (measured: 2.4 cm penetration and a ±0.02 m/s
oscillation under a 300 N push); hydroelastic contact gives a pressure patch
(0.03 mm, at rest)."""


MESH_RESOLUTION_HINT = 0.1


HUNT_CROSSLEY_DISSIPATION = 2.0


FRICTION = CoulombFriction(0.5, 0.5)


OBSTACLE_COLOUR = Rgba(0.55, 0.55, 0.6, 1.0)


MOVING_COLOUR = Rgba(0.9, 0.55, 0.15, 1.0)


def contact_properties(hydroelastic: bool = True) -> ProximityProperties:
    """Contact material of the obstacles. Without ``hydroelastic`` (kinematic
    mode: nothing is in contact dynamics) no pressure-field mesh is built, a
    large part of building a world of many obstacles (docs/design.md §6.2)."""
    properties = ProximityProperties()
    AddContactMaterial(dissipation=HUNT_CROSSLEY_DISSIPATION, point_stiffness=POINT_STIFFNESS,
                       friction=FRICTION, properties=properties)
    if hydroelastic:
        AddCompliantHydroelasticProperties(MESH_RESOLUTION_HINT, HYDROELASTIC_MODULUS,
                                           properties)
    return properties
