"""The tuned parameters: Tables 7.2 and 7.5 (attitude, position MPC) and a space of our own for the pose NMPC.

A parameter names a config field (``section.field``, or ``section.field.i`` for element ``i`` of a
vector), its span, whether it is an integer (with a step) and whether it is searched on a log
scale. Integers may be scaled on the way into the config: T_s is searched in milliseconds, as the
thesis does (Eq. 7.4), and written in seconds.

The attitude span follows App. G.6.2 where Table 7.2 disagrees with it (E13): the quaternion weight
on [10^3, 10^5] and the rate weight on [1, 100] (the BO's span; the training draws used [1, 10]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import optuna

from octospar.errors import InputError


@dataclass(frozen=True)
class Param:
    """One tuned parameter.

    Attributes
    ----------
    path
        Dotted config path; a last part that is a number indexes a vector field.
    low, high
        The span, in the searched unit (integers: in steps of ``step``).
    scale
        Config value = searched value x scale (T_s: ms searched, s in the config).
    """

    name: str
    path: str
    low: float
    high: float
    log: bool = False
    integer: bool = False
    step: int = 1
    scale: float = 1.0
    description: str = ""

    def distribution(self) -> optuna.distributions.BaseDistribution:
        """The Optuna distribution of this parameter."""
        if self.integer:
            return optuna.distributions.IntDistribution(int(self.low), int(self.high), log=self.log, step=self.step)
        return optuna.distributions.FloatDistribution(self.low, self.high, log=self.log)

    def config_value(self, value: float) -> float | int:
        """The value written into the config for a searched ``value``."""
        if self.integer and self.scale == 1.0:
            return int(value)
        return float(value) * self.scale


def _ts(name: str, path: str, low: int, high: int, step: int, what: str) -> Param:
    return Param(name, path, low, high, integer=True, step=step, scale=1e-3, description=f"{what} [ms]")


def _log(name: str, path: str, low: float, high: float, what: str) -> Param:
    return Param(name, path, low, high, log=True, description=what)


def _axes(name: str, path: str, low: float, high: float, what: str) -> list[Param]:
    return [_log(f"{name}{a}", f"{path}.{i}", low, high, f"{what} ({a})") for i, a in enumerate("xyz")]


#: Table 7.2 with App. G.6.2's weight spans (E13)
ATTITUDE = [
    _ts("T_s", "attitude_mpc.sample_time_s", 8, 16, 1, "T_s,att"),
    Param("N_p", "attitude_mpc.Np", 6, 15, integer=True, description="prediction horizon [samples]"),
    Param("N_c", "attitude_mpc.Nc", 2, 5, integer=True, description="control horizon [samples]"),
    _log("Q_q", "attitude_mpc.Q_q", 1e3, 1e5, "weight on each quaternion error"),
    _log("Q_w", "attitude_mpc.Q_w", 1.0, 100.0, "weight on each body rate (E13)"),
    _log("R", "attitude_mpc.R", 1e3, 1e5, "weight on each torque"),
    _log("R_d", "attitude_mpc.R_d", 1e3, 1e5, "weight on each torque change"),
]

#: Table 7.5 (N_p = 10 and N_c = 4 are fixed there)
POSITION = [
    _ts("T_s", "position_mpc.sample_time_s", 80, 160, 10, "T_s,pos"),
    *_axes("Q_", "position_mpc.Q_pos", 1.0, 1e5, "Q_x, Q_y, Q_z"),
    *_axes("Q_d", "position_mpc.Q_vel", 1e3, 1e8, "Q_dx, Q_dy, Q_dz"),
    *_axes("R_", "position_mpc.R", 1.0, 1e5, "R_x, R_y, R_z"),
    *_axes("R_d", "position_mpc.R_d", 1.0, 1e5, "R_dx, R_dy, R_dz"),
]

#: ours: two decades either side of the pose NMPC's defaults; its structure (T_s, N_p, N_c) stays fixed
POSE = [
    *_axes("Q_p", "pose_mpc.Q_p", 1e2, 1e6, "position error"),
    _log("Q_v", "pose_mpc.Q_v", 1.0, 1e4, "each velocity error"),
    _log("Q_q", "pose_mpc.Q_q", 1e2, 1e6, "each vector-part quaternion error"),
    _log("Q_w", "pose_mpc.Q_w", 0.1, 1e3, "each body rate"),
    _log("R", "pose_mpc.R", 1e-2, 1e2, "each rotor force's deviation from feed-forward"),
    _log("R_d", "pose_mpc.R_d", 0.1, 1e3, "each rotor force change"),
]

SPACES: dict[str, list[Param]] = {"attitude": ATTITUDE, "position": POSITION, "pose": POSE}


def space_for(controller: str, overrides: dict[str, Any] | None = None, source: str = "spec") -> list[Param]:
    """The parameter space of a controller with a spec's ``parameters`` overrides applied.

    Parameters
    ----------
    controller
        ``attitude``, ``position`` or ``pose``.
    overrides
        ``{name: {low, high, log, step} | null}``: change a parameter's span or drop it (null); a
        name that is not in the space is added when it gives a ``path`` and its span.

    Raises
    ------
    InputError
        An unknown parameter name without a ``path``, an empty span, a log span that is not positive.
    """
    if controller not in SPACES:
        raise InputError(f"unknown controller {controller!r}; choose one of: {', '.join(SPACES)}", "controller")
    params = {p.name: p for p in SPACES[controller]}
    for name, change in (overrides or {}).items():
        where = f"{source}: parameters.{name}"
        if change is None:
            if name not in params:
                raise InputError(f"{where}: unknown parameter; choose one of: {', '.join(params)}")
            del params[name]
            continue
        if not isinstance(change, dict):
            raise InputError(f"{where}: expected a mapping such as {{low: 1, high: 100}} or null (drop it)")
        unknown = set(change) - {"low", "high", "log", "step", "integer", "path", "scale"}
        if unknown:
            raise InputError(f"{where}.{sorted(unknown)[0]}: unknown key")
        if name not in params and "path" not in change:
            raise InputError(f"{where}: unknown parameter; choose one of: {', '.join(params)} (or give a path)")
        base = params.get(name) or Param(name, str(change["path"]), 0.0, 0.0)
        try:
            fields: dict[str, Any] = {k: (float(v) if k in ("low", "high", "scale") else v) for k, v in change.items()}
            p = replace(base, **fields)
        except (TypeError, ValueError):
            raise InputError(f"{where}: low, high and scale must be numbers") from None
        params[name] = _checked(p, where)
    if not params:
        raise InputError(f"{source}: parameters: nothing left to tune")
    return list(params.values())


def _checked(p: Param, where: str) -> Param:
    if isinstance(p.step, bool) or not isinstance(p.step, int) or not isinstance(p.log, bool):
        raise InputError(f"{where}: step must be an integer and log true or false")
    if not isinstance(p.integer, bool) or not isinstance(p.path, str):
        raise InputError(f"{where}: integer must be true or false and path a dotted config field")
    if not (math.isfinite(p.scale) and p.scale > 0):
        raise InputError(f"{where}: scale must be a positive number (got {p.scale:g})")
    if p.integer and p.log and p.step != 1:
        raise InputError(f"{where}: a log span of integers takes step 1")
    if not (math.isfinite(p.low) and math.isfinite(p.high)) or p.low >= p.high:
        raise InputError(f"{where}: empty span [{p.low:g}, {p.high:g}] (low must be below high)")
    if p.log and p.low <= 0:
        raise InputError(f"{where}: a log span must be positive (got low = {p.low:g})")
    if p.integer and (p.low != int(p.low) or p.high != int(p.high) or p.step < 1):
        raise InputError(f"{where}: an integer span needs integer low and high and a step >= 1")
    return p


def apply(config: dict[str, Any], space: list[Param], values: dict[str, Any]) -> dict[str, Any]:
    """A copy of the config dict with each parameter's value written at its path.

    Raises
    ------
    InputError
        A path that is not in the config.
    """
    out = _copy(config)
    for p in space:
        *sections, last = p.path.split(".")
        node: Any = out
        try:
            for part in sections:
                node = node[int(part)] if isinstance(node, list) else node[part]
            if isinstance(node, list):
                node[int(last)] = p.config_value(values[p.name])
            elif last in node:
                node[last] = p.config_value(values[p.name])
            else:
                raise KeyError(last)
        except (KeyError, IndexError, ValueError, TypeError):
            raise InputError(f"parameters.{p.name}: {p.path} is not a config field") from None
    return out


def _field(config: dict[str, Any], p: Param) -> Any:
    """The config value at a parameter's path; :class:`InputError` if there is none or it is not a number."""
    node: Any = config
    try:
        for part in p.path.split("."):
            node = node[int(part)] if isinstance(node, list) else node[part]
    except (KeyError, IndexError, ValueError, TypeError):
        node = "missing"
    if node is not None and (isinstance(node, bool) or not isinstance(node, (int, float))):
        raise InputError(f"parameters.{p.name}: {p.path} is not a numeric config field")
    return node


def check_paths(config: dict[str, Any], space: list[Param]) -> None:
    """Raise :class:`InputError` unless every parameter names a numeric (or null) field of ``config``."""
    for p in space:
        _field(config, p)


def current_values(config: dict[str, Any], space: list[Param]) -> dict[str, Any] | None:
    """The config's own values in searched units, or None when one is null or lies outside its span (or off
    its step)."""
    out: dict[str, Any] = {}
    for p in space:
        node = _field(config, p)
        if node is None:
            return None
        v = float(node) / p.scale
        if p.integer:
            if abs(v - round(v)) > 1e-6 or (round(v) - p.low) % p.step:
                return None
            v = int(round(v))
        if not p.low <= v <= p.high:
            return None
        out[p.name] = v
    return out


def _copy(node: Any) -> Any:
    if isinstance(node, dict):
        return {k: _copy(v) for k, v in node.items()}
    if isinstance(node, (list, tuple)):
        return [_copy(v) for v in node]
    return node
