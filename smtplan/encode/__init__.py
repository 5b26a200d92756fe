"""The one layer that talks to Z3: problems are written as SMT-LIB text and decoded back.

Nothing outside this package imports z3; everything it returns is plain Python.
"""

from smtplan.encode.smt import SmtProblem, SmtResult

__all__ = ["SmtProblem", "SmtResult"]
