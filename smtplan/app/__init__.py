"""The application layer: the pipeline wired into what a user runs; the command line sits on it.

* :mod:`~smtplan.app.run`: a closed-loop run wired to its sensors, executor and outputs;
* :mod:`~smtplan.app.commands`: what ``plan`` and ``run`` do, as library functions, and
  :mod:`~smtplan.app.notes`: what they say beside their answers;
* :mod:`~smtplan.app.scenarios`: scenarios built and changed in code, checked as files;
* :mod:`~smtplan.app.study`: studies (``smtplan study``), on Dask or local processes;
* :mod:`~smtplan.app.progress`: progress on a terminal or in a log;
* :mod:`~smtplan.app.experiments`: the paper's trials and more, their results and figures;
* :mod:`~smtplan.app.bench`: the benchmarks, their driver and the Performance report;
* :mod:`~smtplan.app.hospitals`: the generator of hospitals of any size;
* :mod:`~smtplan.app.validator`: the plan validator, independent of the planner;
* :mod:`~smtplan.app.paper`: what the paper reports for its trials;
* :mod:`~smtplan.app.checkout`: where the project's trials and domains are.
"""
