"""The one layer that talks to Z3: typed terms in, plain Python values out.

:mod:`~smtplan.encode.terms` holds the terms the planner builds its problems from and their
one printer (SMT-LIB text is the fast path into Z3), :mod:`~smtplan.encode.smt` the problems,
the solving sessions and the decoding of models and cores, :mod:`~smtplan.encode.dl` temporal
networks in difference logic.  Nothing outside this package imports z3 or sees SMT-LIB text;
everything it returns is plain Python.
"""

from smtplan.encode.smt import SmtProblem, SmtResult, SmtStatus

__all__ = ["SmtProblem", "SmtResult", "SmtStatus"]
