"""The benchmarks ``smtplan bench`` runs, and their report.

Each benchmark is a module with a ``main(argv)`` (``python -m smtplan.app.bench.NAME``) that
prints its figures, marks every target ``PASS`` or ``MISS`` and writes its JSON with
``--json PATH``: :mod:`~smtplan.app.bench.temporal`, :mod:`~smtplan.app.bench.planner`,
:mod:`~smtplan.app.bench.inference`, :mod:`~smtplan.app.bench.closed_loop`,
:mod:`~smtplan.app.bench.sim`, :mod:`~smtplan.app.bench.scaling` and
:mod:`~smtplan.app.bench.peers`.  :mod:`~smtplan.app.bench.driver` runs them all and
:mod:`~smtplan.app.bench.report` writes the README's Performance section from their JSON;
:mod:`~smtplan.app.bench.targets` holds the targets of the cost of a planning step, which the
benchmarks judge and the report lists first.
"""
