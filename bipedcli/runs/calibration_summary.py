"""A calibration's summary as typed records: ``CalibrationSummary`` (calibration.json, ``to_dict``), its final
``CalibrationCheck`` (the defaults and the calibrated config on the full push grid, ``SeedWalks`` from more
seeds, optionally the ``RobustnessCheck`` on the robustness set). The keys and their order are
calibration.json's; ``runs.calibrate`` builds them."""

from __future__ import annotations

from dataclasses import asdict, dataclass


@dataclass
class SeedWalks:
    """The calibrated config walked ``duration_s`` from each of ``of`` seeds: ``walked`` of them did."""

    duration_s: float
    walked: int
    of: int
    walks: list


@dataclass
class RobustnessCheck:
    """The calibrated config over the robustness set's quick settings (its table in OUT/``folder``)."""

    folder: str
    set: str
    fraction_passed: float
    fraction_walked: float
    worst_condition: str | None
    walks: int


@dataclass
class CalibrationCheck:
    """The check after the fit: its study folder and wall time, the scores of the defaults and the calibrated
    config (fitted, held out, all seven), the seed walks; the robustness set's when asked for."""

    folder: str
    wall_time_s: float
    scores: dict
    seed_walks: SeedWalks
    robustness: RobustnessCheck | None = None

    def to_dict(self) -> dict:
        out = asdict(self)
        if self.robustness is None:
            out.pop("robustness")
        return out


@dataclass
class CalibrationSummary:
    """How a calibration went: what was fitted to what (and held out), the best values, the evaluations (computed
    now or cached), the optimizer's end, the wall times, the check."""

    name: str
    description: str | None
    parameters: dict[str, list[float]]
    targets: list[str]
    held_out: list[str]
    best: dict[str, float]
    evaluations: int
    evaluations_computed_now: int
    evaluations_cached: int
    optimizer: dict
    fit_wall_time_s: float
    wall_time_s: float
    check: CalibrationCheck

    def to_dict(self) -> dict:
        out = {k: v for k, v in asdict(self).items() if k != "check"}
        out["check"] = self.check.to_dict()
        return out
