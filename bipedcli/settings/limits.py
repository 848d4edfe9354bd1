"""Limits on what a study or calibration file may ask for, checked before anything is expanded or run: names
that become one folder, the number of points and evaluations."""

from __future__ import annotations

import math
import re
from typing import Annotated

from pydantic import AfterValidator


def safe_name(max_len: int = 100):
    """A name that becomes one folder (``results/studies/NAME``): one path component of [A-Za-z0-9._-], not hidden."""

    def check(value: str) -> str:
        if not (value and len(value) <= max_len and value[0] != "." and re.fullmatch(r"[A-Za-z0-9._-]+", value)):
            raise ValueError(f"a name is one plain folder name of at most {max_len} letters, digits, '.', '_' "
                             f"or '-', not starting with '.' (got {value!r})")
        return value

    return Annotated[str, AfterValidator(check)]


SafeName = safe_name(100)

#: the most points a study may expand to (grid or design points x seeds), and evaluations a calibration may make
MAX_STUDY_POINTS = 10000
MAX_CALIBRATION_EVALUATIONS = 20000


def check_study_size(design, seeds) -> int:
    """The number of points a study's ``design`` and ``seeds`` expand to, counted without expanding (ValueError above
    MAX_STUDY_POINTS): a grid is the product of its value counts, one at a time 1 + their sum, random its n."""
    n_seeds = 1 if seeds is None else seeds if isinstance(seeds, int) else len(seeds)
    kind = getattr(design, "kind", None)
    n = (1 if design is None else math.prod(len(v) for v in design.keys.values()) if kind == "grid"
         else 1 + sum(len(v) for v in design.keys.values()) if kind == "one_at_a_time" else design.n)
    total = n * n_seeds
    if total > MAX_STUDY_POINTS:
        raise ValueError(f"the study expands to {total:,} points ({n:,} design points x {n_seeds:,} seeds); at most "
                         f"{MAX_STUDY_POINTS:,}: fewer values, keys or seeds")
    return total


def check_calibration_size(popsize: int, n_parameters: int, maxiter: int) -> int:
    """Differential evolution's most evaluations (ValueError above MAX_CALIBRATION_EVALUATIONS)."""
    total = popsize * n_parameters * (maxiter + 1)
    if total > MAX_CALIBRATION_EVALUATIONS:
        raise ValueError(f"the calibration may make {total:,} evaluations (optimizer.popsize x parameters x "
                         f"(optimizer.maxiter + 1)); at most {MAX_CALIBRATION_EVALUATIONS:,}")
    return total
CalibrationName = safe_name(90)  # its check study is named NAME-check
