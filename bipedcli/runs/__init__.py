"""Runs of experiments as resumable stages: stage records, biped reproduce, studies and calibration."""

#: what the stages' tasks import in a pool worker (``infra.pool.started_pool``: started first, the workers import
#: while the command does); here, not in ``runs.reproduce``, so that the CLI names them before the heavy imports
WORKER_MODULES = ("bipedcli.runs.stages", "bipedcli.experiments.stability.forks")
