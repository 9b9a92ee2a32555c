"""Inspection missions: fly in to stations along the centre line, hold and look, and come back out.

:mod:`~octospar.inspection.spec` reads a mission; :mod:`~octospar.inspection.plan` plans its path around
obstacles and its minimum-jerk legs (:mod:`~octospar.inspection.trajectory`), and
:mod:`~octospar.inspection.attainable` checks them against the rotors; :mod:`~octospar.inspection.fly`
flies it and measures every leg, :mod:`~octospar.inspection.coverage` what the camera saw;
:mod:`~octospar.inspection.campaign` flies it many times and :mod:`~octospar.inspection.safe_depth`
finds the deepest station returned from with a stated probability.
"""

from octospar.inspection.spec import MissionSpec, load_mission, parse_mission

__all__ = ["MissionSpec", "load_mission", "parse_mission"]
