"""The Python API: what ``import octospar`` gives, and what the ``octospar`` command is built on.

Every function takes a config as a :class:`~octospar.params.Config`, a preset name, a YAML file's path,
a mapping of sections (over ``preset:``, by default ``octospar``) or None (the default preset)::

    import octospar

    flight = octospar.fly("octospar", "worst-case", geometry="spar", disturbance=10, duration_s=20)
    print(flight.metrics["distance_m"])
    flight.save("run")            # a folder that `octospar replay run` and `octospar refly run` read
    octospar.replay("run")        # run/replay.html

A block of your own (any object that satisfies the protocols of :mod:`octospar.model.blocks`, or a
factory ``(belief, vehicle, tick_s) -> block``, such as a :class:`~octospar.control.custom.WrenchController`
subclass) flies in place of the configured one: ``octospar.fly(..., controller=MyController)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from octospar.errors import InputError
from octospar.model.vehicle import VehicleModel
from octospar.params import Config
from octospar.params import from_dict as _from_dict
from octospar.params import load_config as _load_file
from octospar.params import preset as _preset
from octospar.studies.flights import Flight

#: the preset the library and every command start from
DEFAULT_PRESET = "octospar"

ConfigLike = Config | str | Path | dict[str, Any] | None


def preset(name: str = DEFAULT_PRESET) -> Config:
    """A named preset: ``octospar`` (the best we have, default), ``thesis`` (the thesis as flown),
    ``table``, ``consistent`` or ``matched``.

    Raises
    ------
    InputError
        An unknown name (the message lists the presets).
    """
    return _preset(name)


def load_config(source: ConfigLike = None, *, preset: str = DEFAULT_PRESET) -> Config:
    """A validated config from a preset name, a YAML file, a mapping of sections or a Config.

    Parameters
    ----------
    source
        None (``preset``), a preset name, a path of a YAML file, a mapping such as
        ``{"pose_mpc": {"R": 2.0}}`` (over its own ``preset:`` key, else ``preset``), or a Config.
    preset
        The base of a file or mapping that names none.

    Raises
    ------
    InputError
        A missing file, bad YAML, an unknown key or a value out of range: one line naming it.
    """
    from octospar.params.config import PRESETS

    if source is None:
        return _preset(preset)
    if isinstance(source, Config):
        return source
    if isinstance(source, dict):
        return _from_dict({"preset": preset, **source}, source="config")
    if isinstance(source, str) and source in PRESETS:
        return _preset(source)
    path = Path(source)
    if not path.suffix and not path.exists():
        raise InputError(f"{source!r} is neither a preset ({', '.join(PRESETS)}) nor a config file", "config")
    return _load_file(path, preset_name=preset)


def design_vehicle(config: ConfigLike = None) -> VehicleModel:
    """The vehicle that the orientation search (§2.3) designs for ``config``: directions, positions, CAM.

    The result can be saved (``vehicle.save(path)``) and flown (``fly(..., vehicle=...)``). (The name is
    not ``design``: ``octospar.design`` is the design subpackage.)
    """
    from octospar.design import vehicle_of

    return vehicle_of(load_config(config))


def fly(config: ConfigLike = None, scenario: str = "stabilization", *, geometry: str | None = None,
        disturbance: float = 10.0, seed: int = 0, duration_s: float = 60.0, vehicle: VehicleModel | None = None,
        controller: Any = None, estimator: Any = None, observer: Any = None, allocator: Any = None,
        progress: Any = None) -> Flight:  # fmt: skip
    """Fly a §7.4 scenario in closed loop.

    Parameters
    ----------
    config
        See :func:`load_config` (default: the ``octospar`` preset).
    scenario
        ``stabilization``, ``normal`` or ``worst-case``.
    geometry
        A built-in: ``thesis`` (the thesis's tube), ``spar`` (the NREL 5-MW box spar), ``duct`` (a still
        1.0 m x 0.8 m rectangular duct) or ``pipe`` (a still circular pipe of 0.8 m); or the path of a
        geometry file (``docs/guides/own-blade.md``); default the config's.
    disturbance
        Multiplier of the random body torques' variance (Table 7.7: 10 or 30) [-].
    seed
        Seed of every random draw of the flight (sensor noise, torques).
    duration_s
        Flight time [s].
    vehicle
        The vehicle flown (default: :func:`design_vehicle` of the config).
    controller, estimator, observer, allocator
        Blocks of your own in place of the configured ones: an object with the protocol of
        :mod:`octospar.model.blocks`, or a factory called as ``factory(belief, vehicle, tick_s)``
        (controller), ``factory(belief, vehicle, dt_s)`` (estimator, observer) or
        ``factory(belief, vehicle)`` (allocator).
    progress
        Optional callable given the fraction flown (0..1).

    Returns
    -------
    Flight
        ``metrics`` (the JSON-ready metrics), ``result`` (time series), ``save(folder)``.
    """
    from octospar.studies.flights import fly as _fly

    blocks = {k: v for k, v in (("controller", controller), ("estimator", estimator), ("observer", observer),
                                ("allocator", allocator)) if v is not None}  # fmt: skip
    return _fly(load_config(config), scenario, disturbance=disturbance, geometry=geometry, seed=seed,
                duration_s=duration_s, vehicle=vehicle, progress=progress, blocks=blocks or None)  # fmt: skip


def refly(folder: str | Path):
    """Fly a saved flight folder again from its files alone (config, vehicle, scenario or mission, seed).

    Returns
    -------
    Flight or InspectionFlight
        A mission's folder (``octospar inspect``, ``InspectionFlight.save``) flies its mission again.
    """
    if (Path(folder) / "inspection.json").is_file():
        from octospar.inspection.fly import refly_inspection

        return refly_inspection(folder)
    from octospar.studies.flights import refly as _refly

    return _refly(Path(folder))


def replay(folder: str | Path, out: str | Path | None = None, *, fps: float = 10.0) -> Path:
    """Write the 3D replay of a saved flight folder as one self-contained HTML file; returns its path.

    Parameters
    ----------
    folder
        A folder written by :meth:`Flight.save` or ``octospar fly --out``.
    out
        The HTML file (default ``folder/replay.html``).
    fps
        Animation frames per second of flight time [Hz].
    """
    from octospar.report.replay import write_replay

    return write_replay(Path(folder), None if out is None else Path(out), fps=fps)


def campaign(spec: str | Path, folder: str | Path | None = None, *, workers: int | None = None,
             scheduler: str | None = None, max_runs: int | None = None, report: bool = True) -> dict[str, Any]:  # fmt: skip
    """Fly a campaign spec (resumable: runs already in ``folder`` are skipped) and return its statistics.

    Parameters
    ----------
    spec
        A campaign spec file (YAML; the format is in the campaign guide).
    folder
        The campaign folder (default ``runs/campaign-NAME``).
    workers, scheduler
        Local Dask worker processes (default one per CPU; 0: none), or a running scheduler's address.
    max_runs
        Fly at most this many of the runs still to do.
    report
        Also write ``summary.md``, figures and ``report.html`` into the folder.

    Returns
    -------
    dict
        :func:`~octospar.studies.campaign.summarize`'s statistics, with ``folder``, ``executed``,
        ``skipped`` and ``runs_per_minute``.
    """
    from octospar.report.campaign import write_campaign_report
    from octospar.studies.campaign import expand, load_spec, run_campaign, summarize

    path = Path(spec)
    s = load_spec(path)
    runs = expand(s, path.parent, str(path))
    where = Path(folder) if folder is not None else Path("runs") / f"campaign-{s.name}"
    where.mkdir(parents=True, exist_ok=True)
    (where / "spec.yaml").write_text(path.read_text(encoding="utf-8"), encoding="utf-8")
    result = run_campaign(runs, where, metrics=s.metrics, workers=workers, scheduler=scheduler, max_runs=max_runs)
    summary = summarize(runs, result.results, s.metrics)
    if report:
        write_campaign_report(where, s.name, summary)
    return {**summary, "folder": str(where), "executed": result.executed, "skipped": result.skipped,
            "runs_per_minute": result.runs_per_minute}  # fmt: skip


def tune(spec: str | Path | dict[str, Any], folder: str | Path | None = None, *, workers: int = 1,
         resume: bool = False, validate_seeds: list[int] | None = None) -> dict[str, Any]:  # fmt: skip
    """Tune an MPC's weights by Bayesian optimisation (a tuning spec file or mapping); writes ``best.yaml``.

    Parameters
    ----------
    spec
        A tuning spec (YAML file or mapping; the format is in the tuning guide). Its flight seeds
        must be below 10,000: those above are reserved for evaluation.
    folder
        The tuning folder (default ``runs/tune-NAME``).
    workers
        Trials at once (more than 1: a Dask LocalCluster).
    resume
        Continue the study in the folder's storage.
    validate_seeds
        Fly the best config on these held-out seeds too (reserved seeds are the honest choice).

    Returns
    -------
    dict
        Counts, the best trial and its config file, the validation flights, timings.
    """
    from octospar.studies.tuning import load_tuning_spec, parse_tuning_spec
    from octospar.studies.tuning import tune as _tune

    s = parse_tuning_spec(spec) if isinstance(spec, dict) else load_tuning_spec(Path(spec))
    where = Path(folder) if folder is not None else Path("runs") / f"tune-{s.name}"
    where.mkdir(parents=True, exist_ok=True)
    return _tune(s, where, resume=resume, workers=workers, validate_seeds=validate_seeds)


def inspect(spec: str | Path | dict[str, Any], *, seed: int | None = None, coverage: bool = True):
    """Plan, check and fly an inspection mission (a mission spec file or mapping).

    Parameters
    ----------
    spec
        A mission spec (YAML file or mapping; the format is in the inspection guide).
    seed
        The flight's seed (default the spec's).
    coverage
        Compute the camera's coverage of the walls.

    Returns
    -------
    InspectionFlight
        ``metrics`` (``status``: completed, collided, diverged, not home or unattainable), ``legs`` (per
        leg), ``coverage``, ``result``; ``save(folder)`` writes a folder that ``replay`` draws.

    Raises
    ------
    InputError
        A bad spec: a field out of range, a station beyond the geometry or too narrow for the vehicle, no
        path past the obstacles.
    """
    from octospar.inspection import load_mission, parse_mission
    from octospar.inspection.fly import fly_inspection

    base = Path(".") if isinstance(spec, dict) else Path(spec).parent
    s = parse_mission(spec) if isinstance(spec, dict) else load_mission(spec)
    return fly_inspection(s, base_dir=base, seed=seed, with_coverage=coverage)


def safe_depth(spec: str | Path | dict[str, Any], folder: str | Path | None = None, *, probability: float = 0.95,
               runs: int | None = None, workers: int | None = None, every: bool = False):  # fmt: skip
    """The deepest of a mission's stations reached and returned from with a Wilson lower bound >= ``probability``.

    Parameters
    ----------
    spec
        A mission spec (file or mapping): its stations are the candidate depths, its ``mismatch`` the
        model mismatch drawn per run, its ``seed`` the first run's seed.
    folder
        Where the runs are stored (default ``runs/safe-depth-NAME``; a second call resumes).
    probability, runs, workers, every
        See :func:`~octospar.inspection.safe_depth.find_safe_depth`.

    Returns
    -------
    SafeDepth
        ``safe_depth_m`` (None if not even the shallowest station is safe) and every depth flown.
    """
    from octospar.inspection import load_mission, parse_mission
    from octospar.inspection.safe_depth import find_safe_depth

    base = Path(".") if isinstance(spec, dict) else Path(spec).parent
    s = parse_mission(spec) if isinstance(spec, dict) else load_mission(spec)
    where = Path(folder) if folder is not None else Path("runs") / f"safe-depth-{s.name}"
    return find_safe_depth(s, where, probability=probability, runs=runs, workers=workers, every=every, base_dir=base)


def codesign(spec: str | Path | dict[str, Any], folder: str | Path | None = None, *, trials: int | None = None,
             workers: int = 0, scheduler: str | None = None,
             evaluate: Sequence[int] | None = None) -> dict[str, Any]:  # fmt: skip
    """Choose the vehicle's size, rotor directions and rotor by closed-loop flights (a co-design spec).

    Parameters
    ----------
    spec
        A co-design spec (YAML file or mapping; the format is in the co-design guide). Its seeds must be
        below 10,000.
    folder
        The study folder (default ``runs/codesign-NAME``); a study already there is resumed.
    trials
        Trials in all, earlier runs' included (default: the spec's).
    workers
        Flights at once (more than 1: a Dask LocalCluster); 0 or 1: one after another in this process.
    scheduler
        A running Dask scheduler's address (``tcp://HOST:PORT``), instead of a local cluster.
    evaluate
        Seeds reserved for evaluation (10,000 and up): then fly the front and the base again on them, the
        rotor-out flights on the first, and write ``evaluation.md`` (only what is missing flies).

    Returns
    -------
    dict
        Counts, the Pareto front (each a trial folder with ``vehicle.json``), the base's design, timings.
    """
    from octospar.codesign.run import codesign as _codesign

    return _codesign(spec, folder, trials=trials, workers=workers, scheduler=scheduler, evaluate=evaluate)


__all__ = ["DEFAULT_PRESET", "Flight", "campaign", "codesign", "design_vehicle", "fly", "inspect", "load_config",
           "preset", "refly", "replay", "safe_depth", "tune"]  # fmt: skip
