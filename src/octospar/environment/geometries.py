"""The built-in geometries, the geometry a blade config flies, and choosing one by name or file.

Built-ins (:data:`~octospar.params.environment.GEOMETRIES`):

* ``thesis``: the thesis's tube (Eq. 3.41-3.42, the config's ``wall_offset_m`` and ``wall_slope``);
* ``spar``: the square box spar of the NREL 5-MW blade (Tables B.1-B.2), depths from the root;
* ``duct``: a straight rectangular duct, 1.0 m wide (x) and 0.8 m high (z), 20 m long, standing still;
* ``pipe``: a straight circular pipe of 0.8 m diameter, 20 m long, standing still.

The duct and the pipe are the lab set-ups that the thesis's future work suggests (§8: "rectangular,
cylindrical or other types of pipes"). A geometry of one's own comes from a geometry file
(:mod:`~octospar.environment.geometry_file`) and is carried by the config (``blade.shape``,
``blade.sections``, ``blade.motion``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

import numpy as np

from octospar.environment.geometry import Geometry, Sections, Tube, sections_of
from octospar.environment.spar import SECTION_X_M, SECTION_Z_M, SPAR_HEIGHT_M, SPAR_LENGTH_M
from octospar.errors import InputError
from octospar.params import Blade
from octospar.params.environment import GEOMETRIES, Motion

#: a lab set-up does not swing with the blade
STILL = Motion(deflection_x_m=0.0, deflection_z_m=0.0)

_SPAR = Sections("spar", "rectangle", SPAR_LENGTH_M, height_m=SPAR_HEIGHT_M, width_m=SPAR_HEIGHT_M,
                 centre_x_m=SECTION_X_M, centre_z_m=SECTION_Z_M, note="Tables B.1-B.2, depth y from the blade root")  # fmt: skip
_LAB = "depth y from its entrance, where the flight starts; it stands still"
_DUCT = Sections("duct", "rectangle", np.array([0.0, 20.0]), height_m=np.array([0.8, 0.8]),
                 width_m=np.array([1.0, 1.0]), motion=STILL, note=f"a 1.0 m x 0.8 m duct, {_LAB}")  # fmt: skip
_PIPE = Sections("pipe", "circle", np.array([0.0, 20.0]), diameter_m=np.array([0.8, 0.8]), motion=STILL,
                 note=f"a 0.8 m pipe, {_LAB}")  # fmt: skip

#: the built-ins by name, each built from the blade config (the tube takes its walls from it)
BUILT_IN: dict[str, Callable[[Blade], Geometry]] = {
    "thesis": lambda b: Tube(b.wall_offset_m, b.wall_slope),
    "spar": lambda b: _SPAR,
    "duct": lambda b: _DUCT,
    "pipe": lambda b: _PIPE,
}
assert tuple(BUILT_IN) == GEOMETRIES
#: other names the docs use for a built-in (the thesis's linear tube is "the tube" in prose)
ALIASES = {"tube": "thesis"}


@lru_cache(maxsize=64)
def geometry_of(blade: Blade) -> Geometry:
    """The geometry that a blade config flies: a built-in, or the one of its own it carries."""
    if blade.sections is not None:
        assert blade.shape is not None  # the config checks them together
        return sections_of(blade.geometry, blade.shape, blade.sections, blade.motion)
    return BUILT_IN[blade.geometry](blade)


def use_geometry(blade: Blade, geometry: str | Path | None) -> Blade:
    """``blade`` flying ``geometry``: a built-in's name (or ``tube`` for ``thesis``), a geometry file, or None
    (the blade's own).

    A file's geometry is carried in the returned config (``shape``, ``sections``, ``motion``, ``obstacles``), so a
    flight saved with it flies again without the file. The name the blade already flies keeps it.

    Raises
    ------
    InputError
        Neither a built-in nor a readable, valid geometry file (the field is ``geometry``).
    """
    if geometry is None or str(geometry) == blade.geometry:
        return blade
    name = ALIASES.get(str(geometry), str(geometry))
    if name in GEOMETRIES:
        return dataclasses.replace(blade, geometry=name, shape=None, sections=None, motion=None, obstacles=())
    if not Path(name).is_file():
        if Path(name).suffix.lower() in (".yaml", ".yml"):
            raise InputError(f"no such geometry file {name!r}", "geometry")
        raise InputError(f"must be one of {', '.join(GEOMETRIES)} or a geometry file (got {name!r})", "geometry")
    from octospar.environment.geometry_file import load_geometry_file

    own = load_geometry_file(Path(name))
    assert own.name is not None  # the loader names it (by default, the file's stem)
    return dataclasses.replace(blade, geometry=own.name, shape=own.shape, sections=own.sections, motion=own.motion,
                               obstacles=own.obstacles)  # fmt: skip


def carry_geometry(blade: Blade, flown: Blade) -> Blade:
    """``blade`` with the geometry that ``flown`` flies (its name and, for one's own, its sections)."""
    fields = ("geometry", "shape", "sections", "motion", "obstacles")
    return dataclasses.replace(blade, **{f: getattr(flown, f) for f in fields})


def depth_note(name: str) -> str:
    """What the depths of a geometry are measured from, for a caption (``geometry `name`: ...``)."""
    g = BUILT_IN[name](Blade()) if name in BUILT_IN else None
    return f"geometry `{name}`: {g.note if g is not None else Geometry.note}"
