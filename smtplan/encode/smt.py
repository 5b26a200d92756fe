"""Write an SMT problem as SMT-LIB 2 text, solve it with Z3, decode the answer.

Why text: building terms through Z3's Python API costs more than solving small networks (the
measurements in ``anchors.md`` section C: ``from_string`` was 4-10x cheaper), so encoders write
strings and Z3 parses them once.  Time points are integers and every solver is configured for
difference logic (``smt.arith.solver=1``, Bellman-Ford based), which keeps networks of
thousands of points fast; with Z3's default arithmetic a 1,000-point network took over a minute.

Names are deterministic: the encoder chooses them (``s7``, ``p12``), so a model or an unsat core
decodes back to the objects they stand for.  Tracked assertions (``track``) are guarded by a
fresh Boolean passed as an assumption, so an unsat core lists their labels.  Soft constraints
(``soft``) and objectives make the problem an optimisation, solved with ``Optimize``; groups of
soft constraints are optimised lexicographically in the order they first appear.
"""

from __future__ import annotations

import time
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import z3

__all__ = ["SmtProblem", "SmtResult", "and_", "diff_le", "implies", "not_", "num", "or_"]


def num(c: int) -> str:
    """An integer literal (SMT-LIB writes negatives as ``(- 5)``)."""
    return str(c) if c >= 0 else f"(- {-c})"


def diff_le(x: str, y: str, c: int) -> str:
    """The difference atom ``y - x <= c``."""
    return f"(<= (- {y} {x}) {num(c)})"


def and_(*parts: str) -> str:
    parts = tuple(p for p in parts if p != "true")
    if any(p == "false" for p in parts):
        return "false"
    if not parts:
        return "true"
    return parts[0] if len(parts) == 1 else f"(and {' '.join(parts)})"


def or_(*parts: str) -> str:
    parts = tuple(p for p in parts if p != "false")
    if any(p == "true" for p in parts):
        return "true"
    if not parts:
        return "false"
    return parts[0] if len(parts) == 1 else f"(or {' '.join(parts)})"


def not_(p: str) -> str:
    if p == "true":
        return "false"
    if p == "false":
        return "true"
    return f"(not {p})"


def implies(a: str, b: str) -> str:
    if a == "true":
        return b
    if a == "false" or b == "true":
        return "true"
    return f"(=> {a} {b})"


@dataclass
class SmtResult:
    """The decoded answer of one solve.

    ``status`` is ``sat``, ``unsat`` or ``unknown`` (a time limit; ``ints``/``bools`` then hold
    the best model found, if any, and ``optimal`` is False).  ``core`` lists the labels of the
    tracked assertions of an unsat core.
    """

    status: str
    ints: dict[str, int] = field(default_factory=dict)
    bools: dict[str, bool] = field(default_factory=dict)
    core: tuple[Any, ...] = ()
    optimal: bool = False
    has_model: bool = False
    reason: str = ""
    seconds: float = 0.0
    build_seconds: float = 0.0

    @property
    def sat(self) -> bool:
        return self.status == "sat"


class SmtProblem:
    """An SMT-LIB problem under construction: declarations, assertions, soft terms, objectives."""

    def __init__(self) -> None:
        self._decls: list[str] = []
        self._names: set[str] = set()
        self._ints: list[str] = []
        self._bools: list[str] = []
        self._asserts: list[str] = []
        self._tracks: dict[str, Hashable] = {}
        self._soft: list[str] = []
        self._soft_groups: list[str] = []
        self._objectives: list[str] = []

    # -- declarations -------------------------------------------------------------------------

    def int(self, name: str) -> str:
        """Declare an integer constant (idempotent) and return its symbol."""
        if name not in self._names:
            self._names.add(name)
            self._ints.append(name)
            self._decls.append(f"(declare-const {name} Int)")
        return name

    def bool(self, name: str) -> str:
        """Declare a Boolean constant (idempotent) and return its symbol."""
        if name not in self._names:
            self._names.add(name)
            self._bools.append(name)
            self._decls.append(f"(declare-const {name} Bool)")
        return name

    # -- assertions -----------------------------------------------------------------------------

    def add(self, expr: str) -> None:
        """Assert ``expr`` (skipping the trivial ``true``)."""
        if expr != "true":
            self._asserts.append(f"(assert {expr})")

    def track(self, expr: str, label: Hashable) -> str:
        """Assert ``expr`` under a fresh tracking literal; return the literal's name."""
        lit = self.bool(f"trk{len(self._tracks)}")
        self._tracks[lit] = label
        self._asserts.append(f"(assert (=> {lit} {expr}))")
        return lit

    def soft(self, expr: str, weight: int, group: str = "soft") -> None:
        """Prefer ``expr`` with ``weight`` (a positive integer) in lexicographic ``group``."""
        if weight <= 0 or expr == "true":
            return
        if group not in self._soft_groups:
            self._soft_groups.append(group)
        self._soft.append(f"(assert-soft {expr} :weight {weight} :id {group})")

    def minimize(self, term: str) -> None:
        """Minimise an integer term after every soft group declared so far."""
        self._objectives.append(f"(minimize {term})")

    @property
    def optimizing(self) -> bool:
        return bool(self._soft or self._objectives)

    @property
    def size(self) -> tuple[int, int, int]:
        """(integer constants, Boolean constants, assertions): a measure of the problem."""
        return len(self._ints), len(self._bools), len(self._asserts)

    def text(self, with_objectives: bool = True) -> str:
        """The problem as one SMT-LIB string (objectives only when ``with_objectives``)."""
        body = self._decls + self._asserts
        if with_objectives:
            body += self._soft + self._objectives
        return "\n".join(body)

    # -- solving -------------------------------------------------------------------------------

    def solve(
        self,
        *,
        timeout_ms: int | None = None,
        optimize: bool | None = None,
        minimize_core: bool = False,
        decode: Iterable[str] | None = None,
    ) -> SmtResult:
        """Solve and decode.

        Parameters
        ----------
        timeout_ms:
            A time limit; when it expires the result is ``unknown`` with the best model so far.
        optimize:
            Use ``Optimize`` (default: when there are soft terms or objectives).
        minimize_core:
            Ask Z3 for a minimal unsat core (slower; for explanations).
        decode:
            Names to read from the model (default: every declared constant).
        """
        t0 = time.perf_counter()
        use_opt = self.optimizing if optimize is None else optimize
        solver: Any = z3.Optimize() if use_opt else z3.Solver()
        solver.set("smt.arith.solver", 1)
        if timeout_ms is not None:
            solver.set("timeout", max(1, int(timeout_ms)))
        if minimize_core:
            solver.set("smt.core.minimize", True)
        solver.from_string(self.text(with_objectives=use_opt))
        assumptions = [z3.Bool(lit) for lit in self._tracks]
        t1 = time.perf_counter()
        answer = solver.check(*assumptions)
        t2 = time.perf_counter()
        result = SmtResult(status=str(answer), build_seconds=t1 - t0, seconds=t2 - t1)
        if answer == z3.unsat:
            result.core = tuple(self._tracks[str(c)] for c in solver.unsat_core())
            return result
        if answer == z3.unknown:
            result.reason = solver.reason_unknown()
        try:
            model = solver.model()
        except z3.Z3Exception:
            return result
        result.has_model = True
        result.optimal = answer == z3.sat
        if answer == z3.unknown and not use_opt:
            result.has_model = False
            return result
        _decode(model, result, self._ints, self._bools, decode)
        return result

    def check_tracked_subset(self, labels: Sequence[Hashable]) -> bool:
        """Whether the problem stays satisfiable with only the tracked assertions in ``labels``."""
        solver = z3.Solver()
        solver.set("smt.arith.solver", 1)
        solver.from_string(self.text(with_objectives=False))
        keep = set(labels)
        assumptions = [
            z3.Bool(lit) if lab in keep else z3.Not(z3.Bool(lit))
            for lit, lab in self._tracks.items()
        ]
        return solver.check(*assumptions) == z3.sat


def _decode(
    model: Any,
    result: SmtResult,
    ints: Sequence[str],
    bools: Sequence[str],
    only: Iterable[str] | None,
) -> None:
    """Read integer and Boolean constants from a model (absent ones get 0 / False)."""
    wanted = set(only) if only is not None else None
    values: dict[str, Any] = {}
    for decl in model.decls():
        name = decl.name()
        if wanted is None or name in wanted:
            values[name] = model[decl]
    for name in ints:
        if wanted is not None and name not in wanted:
            continue
        v = values.get(name)
        result.ints[name] = v.as_long() if v is not None else 0
    for name in bools:
        if wanted is not None and name not in wanted:
            continue
        v = values.get(name)
        result.bools[name] = bool(z3.is_true(v)) if v is not None else False
