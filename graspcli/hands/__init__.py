"""Target hands: finger chains (product of exponentials), kinematics, inverse kinematics,
the hand Jacobian, MLS Table 5.4 grasp properties and hardware set-points.

Pure numerics: hand files and URDFs are read by :mod:`graspcli.spec.hand`.
"""
from graspcli.hands.chain import Chain, Joint, JointType
from graspcli.hands.model import Finger, Hand

__all__ = ["Chain", "Joint", "JointType", "Finger", "Hand"]
