"""Studies: a base scenario run under every combination of settings, on Dask or locally.

* :mod:`~smtplan.app.study.spec`: the study file (the base scenario, ``[axes]``, ``[set]``,
  ``[random]``, ``[stats]``), read and checked;
* :mod:`~smtplan.app.study.apply`: a run's settings applied to the base scenario;
* :mod:`~smtplan.app.study.execute`: one run, as a worker runs it;
* :mod:`~smtplan.app.study.pools`: where runs execute (this process, local processes, Dask);
* :mod:`~smtplan.app.study.cache`: results cached by a hash of each run's inputs;
* :mod:`~smtplan.app.study.stats` and :mod:`~smtplan.app.study.tables`: the statistics and
  the files;
* :mod:`~smtplan.app.study.runner`: the whole study (``smtplan study``).
"""

from smtplan.app.study.runner import StudyResult, expand, run_study
from smtplan.app.study.spec import Study, StudyError, read_study

__all__ = ["Study", "StudyError", "StudyResult", "expand", "read_study", "run_study"]
