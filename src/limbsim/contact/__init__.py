"""Contact with a fixed environment: surfaces, contact points on the phalanges, a compliant contact law.

This is the small contact model of the limbsim simulator (seed 000 §2.2 and
Appendix B): points on the fingertips and along the phalanges touch fixed
surfaces (a plane, a cylinder, a sphere, a box or wall) through a compliant
spring–damper normal law that never pulls and regularised Coulomb friction.
Free objects and rich contact belong to the MuJoCo backend; controllers read
contact only through :class:`~limbsim.contact.reading.ForceReading`, so they do
not depend on which simulator produced it.
"""

from .model import ContactModel, ContactState
from .points import ContactPoint, finger_points, fingertip, phalanx_point
from .reading import ForceReading
from .surfaces import Box, Cylinder, Plane, Sphere, Surface

__all__ = ["ContactModel", "ContactState", "ContactPoint", "finger_points", "fingertip", "phalanx_point",
           "ForceReading", "Box", "Cylinder", "Plane", "Sphere", "Surface"]
