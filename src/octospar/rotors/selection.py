"""Choosing the motor/propeller set (§2.3.3, Table 2.3).

Each candidate is judged on the four criteria of §2.3.3: motor and total efficiency at
hover, maximum force and maximum torque, all "larger is better". The choice is a weighted
rank sum (Borda count): every criterion ranks the candidates (1 = best, ties share the
mean rank, a missing value ranks last) and the lowest weighted sum wins. With equal weights
this picks the thesis's candidate 3, the HQ Prop 5045 (rank sums 17.5, 13, 7, 10, 12.5),
matching its argument ("second highest motor efficiency, highest total efficiency, most
force, top 3 in torque"). A plain sum of normalised scores would pick candidate 5 instead,
because of its large torque. Candidates that cannot give the hover force are left out.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import yaml
from scipy.stats import rankdata

from octospar.errors import InputError
from octospar.params import RankingWeights
from octospar.rotors.fit import RotorFit, fit_rotor
from octospar.rotors.thrust_stand import ThrustStandData, read_thrust_stand_csv

CRITERIA = ("motor_efficiency", "total_efficiency", "max_force", "max_torque")
_E4_TOLERANCE = 0.02  # relative difference between a printed and the fitted hover RPM


@dataclass(frozen=True)
class Candidate:
    """A motor/propeller set with its data, fit and hover efficiencies.

    Attributes
    ----------
    id : int
        1-based position in the comparison.
    name : str
        Label (propeller, or file name for an imported log).
    data : ThrustStandData
        The measurements.
    fit : RotorFit
        Fitted characteristics.
    motor_efficiency_pct, total_efficiency_pct : float or None
        Efficiencies at hover [%]: the thesis's for the shipped sets; for an imported log the
        motor efficiency is interpolated at the hover RPM when the log has it.
    printed_hover_rpm : float or None
        The hover RPM printed in App. B.3, for the shipped sets.
    details : dict
        Motor, propeller and ESC names.
    """

    id: int
    name: str
    data: ThrustStandData
    fit: RotorFit
    motor_efficiency_pct: float | None
    total_efficiency_pct: float | None
    printed_hover_rpm: float | None
    details: dict

    @property
    def printed_hover_rpm_matches(self) -> bool | None:
        """Whether App. B.3's hover RPM agrees with the fit within 2 % (None if none printed)."""
        if self.printed_hover_rpm is None:
            return None
        return abs(self.printed_hover_rpm - self.fit.hover_rpm) <= _E4_TOLERANCE * self.fit.hover_rpm

    def criterion(self, name: str) -> float | None:
        """Value of one ranking criterion (larger is better)."""
        return {
            "motor_efficiency": self.motor_efficiency_pct,
            "total_efficiency": self.total_efficiency_pct,
            "max_force": self.fit.max_force_N,
            "max_torque": self.fit.max_torque_Nm,
        }[name]


@dataclass(frozen=True)
class Ranking:
    """Result of :func:`rank`: per-candidate rank sums and the chosen candidate's id."""

    scores: dict[int, float]
    ranks: dict[int, dict[str, float]]
    excluded: tuple[int, ...]
    chosen: int


def shipped_candidates(hover_force_N: float) -> list[Candidate]:
    """The five thesis candidates of App. B.3, fitted for ``hover_force_N`` [N]."""
    folder = resources.files("octospar") / "data" / "rotors"
    index = yaml.safe_load((folder / "candidates.yaml").read_text(encoding="utf-8"))
    out = []
    for entry in index:
        with resources.as_file(folder / entry["file"]) as path:
            data = read_thrust_stand_csv(path, name=entry["name"])
        out.append(
            Candidate(
                id=int(entry["id"]),
                name=entry["name"],
                data=data,
                fit=fit_rotor(data, hover_force_N),
                motor_efficiency_pct=float(entry["motor_efficiency_pct"]),
                total_efficiency_pct=float(entry["total_efficiency_pct"]),
                printed_hover_rpm=float(entry["printed_hover_rpm"]),
                details={k: entry[k] for k in ("propeller", "motor", "esc")},
            )
        )
    return out


def imported_candidates(paths: list[str | Path], hover_force_N: float, first_id: int = 1) -> list[Candidate]:
    """Candidates from thrust-stand CSV logs (see :mod:`octospar.rotors.thrust_stand`)."""
    out = []
    for k, path in enumerate(paths):
        data = read_thrust_stand_csv(path)
        fit = fit_rotor(data, hover_force_N)
        eff = None
        if data.motor_efficiency_pct is not None and np.isfinite(fit.hover_rpm):
            ok = np.isfinite(data.motor_efficiency_pct)
            if ok.sum() >= 2:
                eff = float(np.interp(fit.hover_rpm, data.rpm[ok], data.motor_efficiency_pct[ok]))
        out.append(Candidate(first_id + k, data.name, data, fit, eff, None, None, {"source": str(path)}))
    return out


def rank(candidates: list[Candidate], weights: RankingWeights) -> Ranking:
    """Weighted rank-sum choice among candidates that can give the hover force.

    Raises
    ------
    InputError
        If no candidate reaches the hover force.
    """
    usable = [c for c in candidates if c.fit.max_force_N > c.fit.hover_force_N]
    excluded = tuple(c.id for c in candidates if c not in usable)
    if not usable:
        raise InputError("no rotor candidate reaches the hover force; import stronger sets with --data")
    ranks: dict[int, dict[str, float]] = {c.id: {} for c in usable}
    for crit in CRITERIA:
        values = np.array([c.criterion(crit) if c.criterion(crit) is not None else -np.inf for c in usable])
        r = rankdata(-values, method="average")
        for c, ri in zip(usable, r):
            ranks[c.id][crit] = float(ri)
    scores = {cid: sum(getattr(weights, k) * v for k, v in rk.items()) for cid, rk in ranks.items()}
    chosen = min(scores, key=lambda cid: (scores[cid], cid))
    return Ranking(scores=scores, ranks=ranks, excluded=excluded, chosen=chosen)
