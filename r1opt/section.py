"""The base of every config section (a frozen pydantic model) and the field types sections share.

Each stage owns its section in its own ``config`` module (``r1opt/qp/config.py``, …); :mod:`r1opt.config`
assembles them into the file's root :class:`~r1opt.config.Config`. Sections are immutable: a changed
copy comes from :meth:`Section.replace` / :meth:`Section.override`, validated like the file itself.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError

from r1opt.errors import R1optError, one_line


class ConfigError(R1optError):
    """A configuration (file or override) that cannot be used; the message names the file and the field."""


def describe(exc: ValidationError, prefix: str = "") -> str:
    """One phrase per problem of a pydantic error, each naming the dotted field (``prefix`` + its location)."""
    def phrase(err: dict) -> str:
        field = prefix + ".".join(str(p) for p in err["loc"])
        if err["type"] == "extra_forbidden":
            return f"unknown field '{field}'"
        if err["type"] == "missing":
            return f"missing field '{field}'"
        if err["type"] == "value_error":  # a validator's own message, which says what it got
            return f"field '{field}': {err['ctx']['error']}"
        return f"field '{field}': {err['msg']} (got {one_line(repr(err.get('input')), 60)})"
    return "; ".join(phrase(e) for e in exc.errors())


class Section(BaseModel):
    """Base of every config section: immutable, strict types, no unknown fields."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    def replace(self, **fields: Any):
        """A copy with ``fields`` changed, re-validated: a bad value or unknown name raises :class:`ConfigError`."""
        return self._replace(fields, "")

    def override(self, path: str, value: Any):
        """A copy with the dotted field ``path`` (``"planner.mpc.horizon"``) set to ``value``, re-validated."""
        return self._override(path, value, "")

    def _replace(self, fields: dict[str, Any], prefix: str):
        try:
            return type(self).model_validate({**dict(self), **fields})
        except ValidationError as exc:
            raise ConfigError(f"config override: {describe(exc, prefix)}") from None

    def _override(self, path: str, value: Any, prefix: str):
        head, _, rest = path.partition(".")
        if rest:
            child = getattr(self, head, None) if head in type(self).model_fields else None
            if not isinstance(child, Section):
                raise ConfigError(f"config override: unknown section '{prefix}{head}'")
            value = child._override(rest, value, f"{prefix}{head}.")
        return self._replace({head: value}, prefix)


def _array_to_tuple(value: Any) -> Any:
    """TOML arrays arrive as lists; fixed-length config vectors are tuples."""
    return tuple(value) if isinstance(value, list) else value


def _path_from_string(value: Any) -> Any:
    return Path(value) if isinstance(value, str) else value


#: a file path; TOML strings become :class:`~pathlib.Path` (relative ones resolved against the file's folder)
FilePath = Annotated[Path, BeforeValidator(_path_from_string)]
#: three positive numbers per planar base coordinate (v_x, v_y, ω) or (x, y, yaw), a TOML array
_Positive = Annotated[float, Field(gt=0.0)]
_NonNegative = Annotated[float, Field(ge=0.0)]
Positive3 = Annotated[tuple[_Positive, _Positive, _Positive], BeforeValidator(_array_to_tuple)]
NonNegative3 = Annotated[tuple[_NonNegative, _NonNegative, _NonNegative], BeforeValidator(_array_to_tuple)]
#: colours: four numbers in [0, 1] (RGBA) or three bytes 0–255 (RGB)
_Unit = Annotated[float, Field(ge=0.0, le=1.0)]
RGBA = Annotated[tuple[_Unit, _Unit, _Unit, _Unit], BeforeValidator(_array_to_tuple)]
_Byte = Annotated[int, Field(ge=0, le=255)]
RGB8 = Annotated[tuple[_Byte, _Byte, _Byte], BeforeValidator(_array_to_tuple)]
