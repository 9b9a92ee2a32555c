"""Geometry files: a hollow structure of one's own, as YAML (with its sections inline or in a CSV).

::

    name: lab-pipe                      # default: the file's stem
    shape: circle                       # or rectangle
    sections:                           # or sections_csv: pipe.csv (relative to this file)
      - {depth_m: 0, diameter_m: 0.8}
      - {depth_m: 20, diameter_m: 0.8}
    motion: {deflection_x_m: 0.0, deflection_z_m: 0.0}   # optional: what it sets of the blade's motion
    obstacles:                          # optional: solids inside, placed about the centre line
      - {kind: cylinder, name: cable, start_m: [-0.4, 10, -0.2], end_m: [0, 10, -0.2], radius_m: 0.05}
      - {kind: box, name: sensor, min_m: [0.2, 12, -0.4], max_m: [0.4, 12.3, -0.3]}

A rectangle's sections give ``height_m`` (along z) and ``width_m`` (along x), and a circle's give
``diameter_m``. Every section may give ``centre_x_m`` and ``centre_z_m``, and only their changes from
the first section count. Depths increase. An obstacle (:class:`~octospar.params.environment.Obstacle`)
is a box (``min_m``, ``max_m``) or a flat-ended cylinder (``start_m``, ``end_m``, ``radius_m``), its
x and z measured from the centre line at its depth. The CSV has a header line naming these columns. The file
is validated like a config: every error is one line naming the field, or the CSV's line.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import Field, TypeAdapter, ValidationError
from pydantic.dataclasses import dataclass

from octospar.errors import InputError, read_input
from octospar.params._types import STRICT
from octospar.params.config import describe_validation_error, reject_nan
from octospar.params.environment import GEOMETRIES, Motion, Obstacle, Section, section_problem

_SECTION = TypeAdapter(Section)
COLUMNS = ("depth_m", "height_m", "width_m", "diameter_m", "centre_x_m", "centre_z_m")


@dataclass(frozen=True, config=STRICT)
class GeometryFile:
    """The content of a geometry file (the sections read from its CSV where it names one)."""

    shape: Annotated[Literal["rectangle", "circle"], Field(description="the cross-section")]
    name: Annotated[str | None, Field(pattern=r"^[A-Za-z0-9][A-Za-z0-9._-]*$", max_length=80)] = None
    sections: tuple[Section, ...] | None = None
    sections_csv: Annotated[str | None, Field(description="a CSV of the sections, relative to the file")] = None
    motion: Motion | None = None
    obstacles: tuple[Obstacle, ...] = ()


def _yaml(path: Path) -> Any:
    text = read_input(path, "geometry file")
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        raise InputError(f"{path}:{where}: {getattr(exc, 'problem', None) or 'invalid YAML'}") from None


def read_sections_csv(path: Path) -> tuple[list[Section], list[int]]:
    """The sections of a CSV file (a header line of :data:`COLUMNS`, one section a line), and their lines.

    Raises
    ------
    InputError
        The file, a column or a value of a line is wrong (named with its line).
    """
    rows = list(csv.reader(io.StringIO(read_input(path, "sections CSV"))))
    if not rows or not any(c.strip() for c in rows[0]):
        raise InputError(f"{path}: line 1: expected a header line ({', '.join(COLUMNS)})")
    head = [c.strip() for c in rows[0]]
    unknown = [c for c in head if c not in COLUMNS]
    if unknown:
        raise InputError(f"{path}: line 1: unknown column {unknown[0]!r}; columns are {', '.join(COLUMNS)}")
    out, lines = [], []
    for n, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(head):
            raise InputError(f"{path}: line {n}: {len(row)} values for {len(head)} columns")
        record: dict[str, Any] = {}
        for key, cell in zip(head, row):
            if cell.strip():
                try:
                    record[key] = float(cell)
                except ValueError:
                    raise InputError(f"{path}: line {n}: {key}: not a number ({cell.strip()!r})") from None
        try:
            out.append(_SECTION.validate_python(record))
        except ValidationError as exc:
            raise InputError(describe_validation_error(exc, f"{path}: line {n}")) from None
        lines.append(n)
    return out, lines


def load_geometry_file(path: str | Path) -> GeometryFile:
    """Read and validate a geometry file; the result has its name and its sections.

    Raises
    ------
    InputError
        One line naming the file and the first bad field (or the CSV and its line).
    """
    path = Path(path)
    data = _yaml(path)
    if not isinstance(data, dict):
        raise InputError(f"{path}: expected a mapping (name, shape, sections), got {type(data).__name__}")
    reject_nan(data, str(path))
    try:
        spec = TypeAdapter(GeometryFile).validate_python(data)
    except ValidationError as exc:
        raise InputError(describe_validation_error(exc, str(path))) from None
    name = spec.name or path.stem
    if name in GEOMETRIES:
        raise InputError(f"{path}: name: {name!r} is a built-in geometry's; give the file a name of its own")
    if (spec.sections is None) == (spec.sections_csv is None):
        raise InputError(f"{path}: sections: give either sections or sections_csv")
    sections, where = spec.sections, [f"{path}: sections.{i}." for i in range(len(spec.sections or ()))]
    whole = f"{path}: sections: "
    if spec.sections_csv is not None:
        csv_path = path.parent / spec.sections_csv
        read, lines = read_sections_csv(csv_path)
        sections, where, whole = tuple(read), [f"{csv_path}: line {n}: " for n in lines], f"{csv_path}: "
    assert sections is not None
    problem = section_problem(spec.shape, sections)
    if problem is not None:
        index, what = problem
        raise InputError(f"{whole if index is None else where[index]}{what}")
    return GeometryFile(shape=spec.shape, name=name, sections=sections, motion=spec.motion, obstacles=spec.obstacles)
