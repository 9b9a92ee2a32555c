"""Motor/propeller data: thrust-stand import, static fits and the choice of a rotor."""

from octospar.rotors.fit import RotorFit, fit_rotor, quadratic_through_origin, speed_for_force
from octospar.rotors.selection import CRITERIA, Candidate, Ranking, imported_candidates, rank, shipped_candidates
from octospar.rotors.thrust_stand import ThrustStandData, read_thrust_stand_csv

__all__ = [
    "CRITERIA",
    "Candidate",
    "Ranking",
    "RotorFit",
    "ThrustStandData",
    "fit_rotor",
    "imported_candidates",
    "quadratic_through_origin",
    "rank",
    "read_thrust_stand_csv",
    "shipped_candidates",
    "speed_for_force",
]
