"""Settings of the world: blade, ground/ceiling effect, random torques, sensors, integration (§3)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, model_serializer, model_validator
from pydantic.dataclasses import dataclass

from octospar.params._types import STRICT, NonNeg, Pos

#: the built-in geometries (:mod:`octospar.environment.geometries` builds them): the thesis's tube,
#: the NREL 5-MW box spar, a straight rectangular duct and a circular pipe (the lab set-ups of §8)
GEOMETRIES = ("thesis", "spar", "duct", "pipe")
#: what a geometry option takes (the command line's help)
GEOMETRY_HELP = f"A built-in geometry ({', '.join(GEOMETRIES)}) or a geometry file (.yaml); default the config's."

Size = Annotated[float | None, Field(ge=0, le=50)]


@dataclass(frozen=True, config=STRICT)
class Section:
    """One cross-section of a geometry of one's own: its depth, its size and its centre.

    A ``rectangle``'s section gives ``height_m`` and ``width_m``, a ``circle``'s ``diameter_m``.
    """

    depth_m: Annotated[float, Field(ge=0, le=1000, description="depth y along the blade [m]")]
    height_m: Annotated[Size, Field(description="rectangle: inner height, along z [m]")] = None
    width_m: Annotated[Size, Field(description="rectangle: inner width, along x [m]")] = None
    diameter_m: Annotated[Size, Field(description="circle: inner diameter [m]")] = None
    centre_x_m: Annotated[float, Field(ge=-100, le=100, description="centre x [m] (only changes count)")] = 0.0
    centre_z_m: Annotated[float, Field(ge=-100, le=100, description="centre z [m] (only changes count)")] = 0.0


Coord = Annotated[float, Field(ge=-100, le=1000)]


@dataclass(frozen=True, config=STRICT)
class Obstacle:
    """A solid inside a geometry (a cable run, a bulkhead's frame, a sensor): a box or a cylinder.

    Its coordinates are (x, y, z) with y the depth and x, z measured from the centre line at that
    depth, as the walls are, so it moves with the blade. A ``box`` spans ``min_m`` to ``max_m``; a
    ``cylinder`` (flat ends) runs from ``start_m`` to ``end_m`` with ``radius_m``.
    """

    kind: Annotated[Literal["box", "cylinder"], Field(description="box or cylinder")]
    name: Annotated[str | None, Field(max_length=40, description="its name in events and the replay")] = None
    min_m: Annotated[tuple[Coord, Coord, Coord] | None, Field(description="box: lowest corner (x, y, z) [m]")] = None
    max_m: Annotated[tuple[Coord, Coord, Coord] | None, Field(description="box: highest corner (x, y, z) [m]")] = None
    start_m: Annotated[tuple[Coord, Coord, Coord] | None, Field(description="cylinder: axis start (x, y, z) [m]")] = (
        None
    )
    end_m: Annotated[tuple[Coord, Coord, Coord] | None, Field(description="cylinder: axis end (x, y, z) [m]")] = None
    radius_m: Annotated[float | None, Field(gt=0, le=50, description="cylinder: radius [m]")] = None

    @model_validator(mode="after")
    def _shape(self):
        own = ("min_m", "max_m") if self.kind == "box" else ("start_m", "end_m", "radius_m")
        other = ("start_m", "end_m", "radius_m") if self.kind == "box" else ("min_m", "max_m")
        for f in own:
            if getattr(self, f) is None:
                raise ValueError(f"{f}: a {self.kind} needs it")
        for f in other:
            if getattr(self, f) is not None:
                raise ValueError(f"{f}: a {self.kind} takes {', '.join(own)} only")
        if self.kind == "box" and any(a >= b for a, b in zip(self.min_m, self.max_m)):  # type: ignore[arg-type]
            raise ValueError(f"max_m: must exceed min_m on every axis (got {self.min_m} to {self.max_m})")
        if self.kind == "cylinder" and self.start_m == self.end_m:
            raise ValueError("end_m: must differ from start_m")
        return self

    @property
    def label(self) -> str:
        """Its name, or its kind."""
        return self.name or self.kind

    @model_serializer(mode="wrap")
    def _without_unused(self, handler) -> dict[str, Any]:
        return {k: v for k, v in handler(self).items() if v is not None}


@dataclass(frozen=True, config=STRICT)
class Motion:
    """The blade's motion where a geometry sets its own (null fields: the scenario's)."""

    deflection_x_m: Annotated[float | None, Field(ge=-50, le=50, description="tip deflection x_def [m]")] = None
    deflection_z_m: Annotated[float | None, Field(ge=-50, le=50, description="tip deflection z_def [m]")] = None
    frequency_hz: Annotated[float | None, Field(ge=0, le=100, description="oscillation frequency [Hz]")] = None


def section_problem(shape: str, sections: tuple[Section, ...]) -> tuple[int | None, str] | None:
    """What is wrong with the ``sections`` of a ``shape``, or None.

    Returns
    -------
    tuple or None
        The index of the bad section (None: the list as a whole) and ``field: what is wrong``.
    """
    if len(sections) < 2:
        return None, f"give at least two sections, the first and the last (got {len(sections)})"
    own = ("diameter_m",) if shape == "circle" else ("height_m", "width_m")
    other = ("height_m", "width_m") if shape == "circle" else ("diameter_m",)
    for i, s in enumerate(sections):
        for name in own:
            if getattr(s, name) is None:
                return i, f"{name}: a {shape}'s section needs it"
        for name in other:
            if getattr(s, name) is not None:
                return i, f"{name}: a {shape}'s section takes {' and '.join(own)} only"
        if i and s.depth_m <= sections[i - 1].depth_m:
            return i, f"depth_m: depths must increase (got {s.depth_m:g} after {sections[i - 1].depth_m:g})"
    return None


@dataclass(frozen=True, config=STRICT)
class Blade:
    """The blade interior the vehicle flies in (§1.2, §2.2, Eq. 3.41-3.42, Tables B.1-B.2, E10).

    ``geometry`` names a built-in geometry (:data:`GEOMETRIES`), or a geometry of one's own whose
    ``shape``, ``sections`` and ``motion`` the config then carries (a geometry file's content, so that a
    saved flight flies again from its folder alone).
    """

    geometry: Annotated[
        str,
        Field(
            pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$",
            max_length=80,
            description="thesis: linear walls in z, point vehicle; spar: square box spar of Table B.2; duct: "
            "1.0 m x 0.8 m, pipe: 0.8 m diameter (both 20 m, still); or a geometry of one's own (shape, sections)",
        ),
    ] = "thesis"
    length_m: Annotated[float, Field(gt=0, le=300, description="blade length L [m] (NREL 5-MW)")] = 61.5
    deflection_x_m: Annotated[float, Field(ge=-50, le=50, description="tip deflection out of plane x_def [m]")] = 6.0
    deflection_z_m: Annotated[float, Field(ge=-50, le=50, description="tip deflection in plane z_def [m]")] = -0.8
    frequency_hz: Annotated[float, Field(ge=0, le=100, description="oscillation frequency [Hz]")] = 0.699
    trajectory: Annotated[
        Literal["code", "equation"],
        Field(description="code: App. G.2 (half amplitude, x leads by pi/2, E10); equation: Eq. 2.1-2.2"),
    ] = "code"
    phase_time_s: Annotated[float, Field(ge=0, description="time at which the oscillation phase is zero [s]")] = 1.0
    wall_offset_m: Annotated[float, Field(gt=0, le=10, description="thesis walls z = +-(offset - slope*y) [m]")] = 0.615
    wall_slope: Annotated[float, Field(ge=0, le=1, description="thesis wall slope [m/m] (Eq. 3.41-3.42)")] = 0.012
    vehicle_radius_m: Annotated[
        float, Field(ge=0, le=5, description="vehicle radius, D_max/2, where the vehicle is not a point [m]")
    ] = 0.25
    hull: Annotated[
        Literal["sphere", "casings"],
        Field(
            description="what meets the walls: sphere, one of vehicle_radius_m; casings, the central case and a "
            "sphere about each rotor's casing inside it, turning with the attitude (environment.hull)"
        ),
    ] = "sphere"
    shape: Annotated[
        Literal["rectangle", "circle"] | None, Field(description="a geometry of one's own: its cross-section")
    ] = None
    sections: Annotated[
        tuple[Section, ...] | None, Field(description="a geometry of one's own: its sections, depths increasing")
    ] = None
    motion: Annotated[
        Motion | None, Field(description="a geometry of one's own: the blade motion it sets (null: the scenario's)")
    ] = None
    obstacles: Annotated[
        tuple[Obstacle, ...],
        Field(description="solids inside the geometry (boxes, cylinders) the vehicle must not touch"),
    ] = ()

    @model_validator(mode="after")
    def _own_geometry(self):
        if self.sections is None:
            if self.geometry not in GEOMETRIES:
                raise ValueError(f"geometry: must be one of {', '.join(GEOMETRIES)} or come with its shape and "
                                 f"sections (got {self.geometry!r})")  # fmt: skip
            if self.shape is not None or self.motion is not None:
                raise ValueError("shape, motion: only with the sections of a geometry of one's own")
            return self
        if self.geometry in GEOMETRIES:
            raise ValueError(
                f"geometry: {self.geometry!r} is a built-in's name; name a geometry of one's own otherwise"
            )
        if self.shape is None:
            raise ValueError("shape: a geometry of one's own needs one (rectangle or circle)")
        problem = section_problem(self.shape, self.sections)
        if problem is not None:
            index, what = problem
            raise ValueError(f"sections: {what}" if index is None else f"sections.{index}.{what}")
        return self

    @model_serializer(mode="wrap")
    def _without_unused(self, handler) -> dict[str, Any]:
        """A built-in geometry's blade is written without the empty fields of one's own geometry."""
        out = handler(self)
        if not out.get("obstacles"):
            out.pop("obstacles", None)
        return {k: v for k, v in out.items() if v is not None or k not in ("shape", "sections", "motion")}


@dataclass(frozen=True, config=STRICT)
class GroundEffect:
    """Ground and ceiling effect (§3.5.1, Table 3.2, App. G.4), from the centre or from every rotor disc."""

    enabled: bool = True
    model: Annotated[
        Literal["auto", "centre", "rotors"],
        Field(
            description="centre: global-z thrust from the vehicle's centre (the thesis's); rotors: each disc "
            "against each wall; auto: rotors in the spar, centre in the thesis's tube (a point vehicle)"
        ),
    ] = "auto"
    rotor_radius_m: Annotated[float, Field(gt=0, le=1, description="propeller radius R [m]")] = 0.0635
    rho: Annotated[float, Field(ge=0, le=10, description="tuning parameter rho [-]")] = 1.0
    a1: Annotated[float, Field(gt=0, le=10, description="ceiling tuning parameter a_1 [-]")] = 0.9
    a2: Annotated[float, Field(ge=0, le=10, description="ceiling tuning parameter a_2 [m]")] = 0.5
    active_radii: Annotated[float, Field(gt=0, le=100, description="effect is on within this many R of a wall")] = 5.0
    max_factor: Annotated[
        float | None,
        Field(gt=1, description="cap on T_out/T_in; null: none, as in the thesis (Eq. 3.46 has a pole at R/4)"),
    ] = None


@dataclass(frozen=True, config=STRICT)
class Disturbance:
    """Random body torques (§3.5.2, Table 3.3, E14), held between draws."""

    multiplier: Annotated[float, Field(ge=0, le=1e4, description="scales the variances (0: no torques)")] = 1.0
    torque_variance_Nm2: Annotated[
        tuple[NonNeg, NonNeg, NonNeg], Field(description="roll, pitch, yaw torque variances [N^2 m^2] (Table 3.3)")
    ] = (1.87e-5, 1.18e-4, 4.28e-5)
    hold_rate_hz: Annotated[float, Field(gt=0, le=1e4, description="rate of new torque draws [Hz]")] = 100.0


@dataclass(frozen=True, config=STRICT)
class Sensors:
    """White-noise measurements (§3.6, Table 3.5)."""

    rate_hz: Annotated[float, Field(gt=0, le=1e4, description="sample rate of all measurements [Hz]")] = 100.0
    var_position_m2: NonNeg = 4e-4
    var_velocity_m2_s2: NonNeg = 1e-3
    var_acceleration_m2_s4: NonNeg = 1e-2
    var_rate_rad2_s2: NonNeg = 4e-4
    var_quaternion: NonNeg = 4e-4
    dropout: Annotated[
        tuple[NonNeg, Pos] | None, Field(description="(start, duration) [s] with no measurement delivered")
    ] = None
    dropout_period_s: Annotated[
        float | None,
        Field(gt=0, le=3600, description="repeated drop-outs: one every this long, the first at t = period [s]"),
    ] = None
    dropout_length_s: Annotated[float, Field(gt=0, le=3600, description="length of each repeated drop-out [s]")] = 0.5
    dropout_channels: Annotated[
        Literal["all", "position"],
        Field(
            description="what a drop-out takes: every sensor, or the external position and velocity fix "
            "(the IMU's acceleration, rates and attitude still arrive)"
        ),
    ] = "all"
    outlier_probability: Annotated[
        float, Field(ge=0, le=1, description="chance that a sample carries a spike (outlier) [-]")
    ] = 0.0
    outlier_sigma: Annotated[
        float, Field(ge=0, le=1e4, description="size of a spike, in standard deviations of each entry's noise [-]")
    ] = 20.0
    position_bias_m: Annotated[tuple[float, float, float], Field(description="constant position bias [m]")] = (0, 0, 0)
    position_drift_m_s: Annotated[
        tuple[float, float, float], Field(description="position bias growing from t = 0 at this rate [m/s]")
    ] = (0, 0, 0)


@dataclass(frozen=True, config=STRICT)
class Simulation:
    """Integration of the plant."""

    dt_s: Annotated[float, Field(gt=0, le=0.01, description="fixed integration step [s] (RK4)")] = 0.001
    compiled: Annotated[
        bool, Field(description="compile the plant's, the MPCs' and the filters' functions to C (gcc) when available")
    ] = True
    ideal_rotors: Annotated[bool, Field(description="rotor forces follow their commands at once")] = False
    collisions: Annotated[bool, Field(description="end the flight when the vehicle touches a wall")] = True


@dataclass(frozen=True, config=STRICT)
class Truth:
    """The plant's own parameters where they differ from what the estimators and controllers believe.

    Every ``null`` takes the believed value (``vehicle`` / ``rotor``); the plant alone sees these,
    so a flight with them is a model-mismatch flight.
    """

    mass_kg: Annotated[float | None, Field(gt=0, le=100, description="true mass [kg]")] = None
    inertia_kg_m2: Annotated[tuple[Pos, Pos, Pos] | None, Field(description="true principal inertia [kg m^2]")] = None
    drag_N_s_m: Annotated[float | None, Field(ge=0, le=100, description="true translational drag [N s/m]")] = None
    time_constant_s: Annotated[float | None, Field(gt=0, le=10, description="true rotor time constant [s]")] = None
    dead_time_s: Annotated[float | None, Field(ge=0, le=1, description="true rotor dead time [s]")] = None
    mass_scale: Annotated[
        float | None, Field(gt=0, le=10, description="true mass over believed mass (when mass_kg is null) [-]")
    ] = None
    inertia_scale: Annotated[
        tuple[Pos, Pos, Pos] | None,
        Field(description="true principal inertia over believed, per axis (when inertia_kg_m2 is null) [-]"),
    ] = None
    rotor_gain: Annotated[
        tuple[NonNeg, ...] | None,
        Field(description="per rotor: true K_F over believed K_F (force realised per N commanded) [-]"),
    ] = None
