"""The experiments: the paper's trials, the trials beyond it, a randomised study, the figures."""

from smtplan.app.experiments.runner import ExperimentConfig, run_experiments

__all__ = ["ExperimentConfig", "run_experiments"]
