"""The temporal core: Allen relations as difference constraints, STNs, their Z3 encoding.

* :mod:`smtplan.temporal.relations`: the relation table of the meta-CSP framework as data,
  and the convex hull of a disjunction of basic relations (:func:`hull`).
* :mod:`smtplan.temporal.stn`: an incremental simple temporal network with exact bounds and
  negative-cycle explanations (:class:`STN`), intervals and relations on it.
* :mod:`smtplan.temporal.dl`: the same networks in Z3's integer difference logic, tracked so
  that an unsat core names the constraints of a negative cycle.

No Z3 type crosses this package's interface.  The Z3 layer is imported on first use, so that
reading a domain (which needs the relation table) does not load Z3.
"""

from __future__ import annotations

from typing import Any

from smtplan.temporal.relations import BASIC_RELATIONS, RELATIONS, RelationSpec, hull, relation
from smtplan.temporal.stn import (
    STN,
    Constraint,
    CycleEdge,
    Interval,
    NegativeCycleError,
    add_interval,
    add_relation,
    relation_constraints,
)

__all__ = [
    "BASIC_RELATIONS",
    "RELATIONS",
    "STN",
    "Constraint",
    "CycleEdge",
    "Interval",
    "NegativeCycleError",
    "RelationSpec",
    "Z3Verdict",
    "add_interval",
    "add_relation",
    "check_with_z3",
    "encode_edges",
    "encode_stn",
    "hull",
    "relation",
    "relation_constraints",
]

_LAZY = {"Z3Verdict", "check_with_z3", "encode_edges", "encode_stn"}


def __getattr__(name: str) -> Any:
    """Import the Z3 layer (:mod:`smtplan.temporal.dl`) when one of its names is used."""
    if name in _LAZY:
        from smtplan.temporal import dl

        return getattr(dl, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
