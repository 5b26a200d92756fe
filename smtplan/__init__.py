"""smtplan: socially aware, human-aware constraint-based planning on Z3.

A re-implementation of the system of "Too Cool for School - Adding Social Constraints in Human
Aware Planning": a domain language, flexible intervals with quantitative Allen relations encoded
as difference logic, context inference, causal planning and scheduling in one SMT problem, hard
and soft social norms, closed-loop execution and a simulated hospital.
"""

__version__ = "0.1.0"
