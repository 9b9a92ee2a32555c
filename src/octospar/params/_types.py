"""Shared pieces of the parameter classes: the strict pydantic config and constrained floats."""

from __future__ import annotations

from typing import Annotated

from pydantic import ConfigDict, Field

#: unknown keys, NaN and infinity are errors; defaults are validated too
STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, validate_default=True)

Pos = Annotated[float, Field(gt=0)]
NonNeg = Annotated[float, Field(ge=0)]
