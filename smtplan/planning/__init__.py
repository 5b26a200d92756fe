"""Causal planning and scheduling: from a problem to a plan, one module per step.

:func:`smtplan.planning.solve.plan` is the pipeline: :mod:`~smtplan.planning.unroll` (the
candidate activities), :mod:`~smtplan.planning.prune`, :mod:`~smtplan.planning.encoder` (one SMT
problem of typed terms), :mod:`~smtplan.planning.search` (the lexicographic optimum and the
earliest makespan), :mod:`~smtplan.planning.build` (the chosen network and its exact bounds) and
:mod:`~smtplan.planning.explain` (why goals stay unplanned); :mod:`~smtplan.planning.plan` is
the answer and :mod:`~smtplan.planning.problem` the question.
"""
