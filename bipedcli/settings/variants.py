"""The boom variants of ``biped variants`` (issue 17: which robot the paper had): the bundled config each starts
from, its overrides and the parts it has that the paper does not."""

from __future__ import annotations

#: (name, bundled config file, --set overrides, the parts the paper does not have)
VARIANTS: tuple[tuple[str, str, list[str], list[str]], ...] = (
    ("free", "default.yaml", [], []),
    ("spring", "spring_boom.yaml", [], ["a pitch spring to the world (robot.boom.pitch: spring)",
                                        "the reset offset alpha (cpg.reset_offset_rad: 0.25)"]),
    # the locked boom's own point (its search's best: the defaults with a locked pitch fall at about 1 s)
    ("locked", "locked_boom.yaml", [], ["a boom that holds the torso's pitch (robot.boom.pitch: locked)"]),
)
NAMES = [v[0] for v in VARIANTS]
