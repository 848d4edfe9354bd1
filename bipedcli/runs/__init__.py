"""Runs of experiments as resumable stages: stage records, biped reproduce, studies and calibration."""
