"""The stages of ``biped reproduce`` and which of them run on the process pool: light to import, so that the
CLI checks ``--only``/``--skip`` and starts the pool's workers before it imports the stages themselves."""

from __future__ import annotations

from bipedcli.infra.errors import BipedError

STAGES = ("learn", "walk", "sweep", "stumble", "floquet", "prc", "gsn", "report")
POOL_STAGES = ("walk", "sweep", "stumble", "floquet", "prc", "gsn")  # the stages that run on the pool
#: what the stages' tasks import in a pool worker (``infra.pool.started_pool``: started first, the workers import
#: while the command does)
WORKER_MODULES = ("bipedcli.runs.stages", "bipedcli.experiments.stability.forks", "bipedcli.experiments.stumble")


def selected(only: list[str] | None, skip: list[str] | None) -> list[str]:
    """The stages to run, in chain order (each option repeated or a comma list: ``--only learn,floquet``); an
    unknown name is one line naming the choices."""
    given = only is not None and len(only) > 0
    only = [n.strip() for v in only or [] for n in v.split(",") if n.strip()] or None
    if given and only is None:
        raise BipedError("--only names no stage; the stages are " + ", ".join(STAGES))
    skip = [n.strip() for v in skip or [] for n in v.split(",") if n.strip()]
    for name in (only or []) + skip:
        if name not in STAGES:
            raise BipedError(f"unknown stage {name!r}; the stages are {', '.join(STAGES)}")
    chosen = [s for s in STAGES if (not only or s in only) and s not in skip]
    if not chosen:
        raise BipedError(f"--only {','.join(only or STAGES)} and --skip {','.join(skip)} leave no stage to run")
    return chosen


def uses_pool(stages: list[str]) -> bool:
    return bool(set(stages) & set(POOL_STAGES))
