"""Contact models: frames, wrench bases, friction cones, their LMI blocks and conic forms.

The one home of the contact model: :mod:`graspcli.contact.models` (the
record and the questions a model answers) and :mod:`graspcli.contact.cones`
(depths, dual cones, slice support, LMI blocks, primitives, conic
constraints) are the only modules that branch on it.
"""
from graspcli.contact.frames import contact_frame, planar_contact_frame
from graspcli.contact.models import Contact, ContactModel

__all__ = ["Contact", "ContactModel", "contact_frame", "planar_contact_frame"]
