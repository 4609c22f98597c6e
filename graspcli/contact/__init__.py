"""Contact models: frames, wrench bases, friction cones and their LMI blocks."""
from graspcli.contact.frames import contact_frame, planar_contact_frame
from graspcli.contact.models import Contact, ContactModel

__all__ = ["Contact", "ContactModel", "contact_frame", "planar_contact_frame"]
