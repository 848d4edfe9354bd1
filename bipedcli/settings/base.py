"""The building blocks of every config model: numbers that refuse booleans, strict models, UTF-8 text."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, BeforeValidator, ConfigDict, StrictBool, field_validator


def _not_bool(value: Any) -> Any:
    if isinstance(value, bool):
        raise ValueError("expected a number, not true/false")
    return value


#: numbers that refuse booleans (``seed: true`` is an error, not seed 1); floats are finite (model config)
Float = Annotated[float, BeforeValidator(_not_bool)]
Int = Annotated[int, BeforeValidator(_not_bool)]
Bool = StrictBool


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True, allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _utf8(cls, value: Any) -> Any:
        return check_utf8(value) if isinstance(value, str) else value


def check_utf8(value: str) -> str:
    """A text value (a file name from the command line) must be valid UTF-8: it goes into config.yaml and JSON."""
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise ValueError("not valid UTF-8 (a file name with such bytes cannot be recorded in config.yaml and the "
                         "provenance); rename the file") from None
    return value
