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

import os
import re
import threading
import time
from collections.abc import Hashable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import z3

__all__ = [
    "Session",
    "SmtProblem",
    "SmtResult",
    "and_",
    "at_most_one",
    "diff_le",
    "implies",
    "not_",
    "num",
    "or_",
]


class _Contexts:
    """Fresh Z3 contexts, the next one made ahead of time on a background thread.

    Why fresh: Z3's choices among equally good answers depend on the order in which terms were
    created in its context, so a context shared across solves lets earlier plans change later
    ones (the same problem gave different, equally good plans).  Why ahead: making a context
    costs 2-7 ms, as much as planning a trial; Z3 releases the interpreter lock while it works,
    so the cost hides behind the planner's own Python.  Forking waits for a context being made
    and the child starts afresh, so the pool is safe under ``multiprocessing``.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._spare: z3.Context | None = None
        self._maker: threading.Thread | None = None
        self._pid = os.getpid()

    def _make(self) -> None:
        ctx = z3.Context()
        with self._lock:
            self._spare = ctx

    def _wait(self) -> None:
        maker = self._maker
        if maker is not None:
            maker.join()
            self._maker = None

    def take(self) -> z3.Context:
        """A context that no solve has used; starts making the next one."""
        if self._pid != os.getpid():
            self.reset()
        self._wait()
        with self._lock:
            ctx, self._spare = self._spare, None
        if ctx is None:
            ctx = z3.Context()
        self._maker = threading.Thread(target=self._make, name="z3-context", daemon=True)
        self._maker.start()
        return ctx

    def before_fork(self) -> None:
        self._wait()

    def reset(self) -> None:
        """Forget the spare and any maker (in a forked child, where no thread survived)."""
        self._maker = None
        self._spare = None
        self._lock = threading.Lock()
        self._pid = os.getpid()


_CONTEXTS = _Contexts()
os.register_at_fork(before=_CONTEXTS.before_fork, after_in_child=_CONTEXTS.reset)


_UNBOUNDED = 4294967295  # Z3's default for smt.max_conflicts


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


def at_most_one(lits: Sequence[str]) -> str:
    """At most one of the literals holds (Z3's cardinality constraint, linear in size)."""
    lits = [x for x in lits if x != "false"]
    if len(lits) <= 1:
        return "true"
    if len(lits) == 2:
        return or_(not_(lits[0]), not_(lits[1]))
    return f"((_ at-most 1) {' '.join(lits)})"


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
        self._label_lit: dict[Hashable, str] = {}
        self._soft: list[tuple[str, str]] = []
        self._soft_terms: list[tuple[str, str, int]] = []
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
        """Assert ``expr`` under the tracking literal of ``label``; return the literal.

        Assertions with equal labels share one literal, so a core names each label once.
        """
        lit = self._label_lit.get(label)
        if lit is None:
            lit = self.bool(f"trk{len(self._tracks)}")
            self._tracks[lit] = label
            self._label_lit[label] = lit
        if expr != "true":
            self._asserts.append(f"(assert (=> {lit} {expr}))")
        return lit

    def soft(self, expr: str, weight: int, group: str = "soft") -> None:
        """Prefer ``expr`` with ``weight`` (a positive integer) in lexicographic ``group``."""
        if weight <= 0 or expr == "true":
            return
        if group not in self._soft_groups:
            self._soft_groups.append(group)
        self._soft.append((group, f"(assert-soft {expr} :weight {weight} :id {group})"))
        self._soft_terms.append((group, expr, weight))

    def order_groups(self, groups: Sequence[str]) -> None:
        """Fix the lexicographic order of soft groups (earlier = more important).

        Groups not listed keep their order of first appearance, after the listed ones.
        """
        rest = [g for g in self._soft_groups if g not in groups]
        self._soft_groups = [*groups, *rest]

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
            rank = {g: i for i, g in enumerate(self._soft_groups)}
            # Z3 optimises soft groups lexicographically in the order they first appear
            body += [line for _, line in sorted(self._soft, key=lambda x: rank[x[0]])]
            body += self._objectives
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
        # a plain solver without Z3's tactic preprocessing: on difference logic it is the
        # fast path (a 10,000-point network checked in 1.5 s instead of 2.4-4 s)
        ctx = _CONTEXTS.take()  # a fresh context per solve: the same input gives the same answer
        solver: Any = z3.Optimize(ctx=ctx) if use_opt else z3.SimpleSolver(ctx=ctx)
        solver.set("smt.arith.solver", 1)
        if timeout_ms is not None:
            solver.set("timeout", max(1, int(timeout_ms)))
        if minimize_core:
            solver.set("smt.core.minimize", True)
        solver.from_string(self.text(with_objectives=use_opt))
        assumptions = [z3.Bool(lit, ctx) for lit in self._tracks]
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

    def session(self, timeout_ms: int | None = None, proof_conflicts: int | None = None) -> Session:
        """An incremental solving session over the hard part (see :class:`Session`)."""
        return Session(self, timeout_ms, proof_conflicts)


class Session:
    """Lexicographic optimisation on one incremental Z3 solver.

    Z3's ``Optimize`` spends 10-20 ms on setting up even a tiny problem; a planning step of the
    hospital needs a few milliseconds.  A session parses the hard part once into a
    ``SimpleSolver`` (difference logic) and optimises the soft groups in order by linear
    search from above (solution-improving): with the current model's cost ``c`` of a group it
    asks for a model of cost at most ``c - 1`` (a pseudo-Boolean bound, which Z3's
    cardinality solver handles alongside difference logic), until that is unsatisfiable, then
    keeps the group at its optimum and goes on with the next.  Bounds are asserted under fresh
    guard literals and switched on by passing the guards as assumptions, which is several
    times cheaper than ``push``/``pop`` on Z3's solver.  Further bounds (a makespan) can be
    tried with :meth:`improve`.  When the time limit expires the last model is kept and the
    result is not proven optimal.

    ``proof_conflicts`` bounds the effort of the checks that can only prove a bound: the
    descent of a ``dense`` group and :meth:`improve`.  Showing that no plan needs fewer new
    activities is a counting argument over symmetric choices (which robot welcomes whom) and
    took 2 s for 8 children and 4 robots, over 10 s for 16, where the bounded search kept the
    same plan in 0.2 s.  A check cut off by the bound keeps the model found so far and the
    result is not proven optimal; the bound counts Z3's conflicts, not time, so the answer
    is the same on every run.
    """

    def __init__(
        self, problem: SmtProblem, timeout_ms: int | None, proof_conflicts: int | None = None
    ) -> None:
        self.problem = problem
        self.proof_conflicts = proof_conflicts
        self._limited = False
        self.deadline = (time.perf_counter() + timeout_ms / 1000.0) if timeout_ms else None
        t0 = time.perf_counter()
        self.ctx = _CONTEXTS.take()  # fresh, so that the same problem gets the same answer
        self.solver: Any = z3.SimpleSolver(ctx=self.ctx)
        self.solver.set("smt.arith.solver", 1)
        self.ctx_ref = self.solver.ctx.ref()
        lines = [problem.text(with_objectives=False)]
        self.groups: dict[str, list[tuple[int, str]]] = {}
        for i, (group, expr, weight) in enumerate(problem._soft_terms):
            name = f"sv{i}"
            lines.append(f"(declare-const {name} Bool)")
            lines.append(f"(assert (or {expr} {name}))")  # sv_i: the soft term is broken
            self.groups.setdefault(group, []).append((weight, name))
        self.solver.from_string("\n".join(lines))
        self.build_seconds = time.perf_counter() - t0
        self.model: Any = None
        self._lits: dict[str, Any] = {}
        self._negs: dict[str, Any] = {}
        self._guards: list[Any] = []  # the bounds in force (assumed in every check)
        self._nguards = 0
        self._decoded: tuple[Any, SmtResult] | None = None
        self.optimal = True
        self.checks = 0
        self.timed_out = False

    def _check(self, extra: Sequence[Any] = (), *, proof: bool = False) -> Any:
        """Check under the guards and ``extra``; a ``proof`` check is bounded in effort."""
        limited = proof and self.proof_conflicts is not None
        if limited != self._limited:
            self.solver.set("smt.max_conflicts", self.proof_conflicts if limited else _UNBOUNDED)
            self._limited = limited
        if self.deadline is not None:
            left = int((self.deadline - time.perf_counter()) * 1000)
            if left <= 0:
                self.timed_out = True
                return z3.unknown
            self.solver.set("timeout", max(1, left))
        self.checks += 1
        # straight to Z3's C API: the Python wrapper re-checks the sort of every assumption
        # on every call, which cost more than the checks themselves on small problems
        lits = [*self._guards, *extra]
        array = (z3.Ast * len(lits))(*(lit.as_ast() for lit in lits))
        answer = z3.CheckSatResult(
            z3.Z3_solver_check_assumptions(self.ctx_ref, self.solver.solver, len(lits), array)
        )
        if answer == z3.unknown:
            if limited and self.solver.reason_unknown() == "max-conflicts-reached":
                self.optimal = False  # cut off: not a time-out, the next checks go on
            else:
                self.timed_out = True
        return answer

    def _guarded(self, expr: str) -> Any:
        """Assert ``expr`` under a fresh guard literal and return the guard."""
        name = f"gd{self._nguards}"
        self._nguards += 1
        self.solver.from_string(f"(declare-const {name} Bool)(assert (=> {name} {expr}))")
        return self._lit(name)

    def _cost(self, terms: Sequence[tuple[int, str]]) -> int:
        m = self.model
        return sum(w for w, name in terms if z3.is_true(m.eval(self._lit(name), True)))

    def _neg(self, name: str) -> Any:
        lit = self._negs.get(name)
        if lit is None:
            lit = self._negs[name] = z3.Not(self._lit(name))
        return lit

    def _lit(self, name: str) -> Any:
        lit = self._lits.get(name)
        if lit is None:
            lit = self._lits[name] = z3.Bool(name, self.ctx)
        return lit

    def _fail(self) -> bool:
        self.optimal = False
        return False

    def minimize_groups(
        self, order: Sequence[str] | None = None, dense: Iterable[str] = ()
    ) -> bool:
        """Optimise every soft group lexicographically; return whether all were proven.

        First the groups that are not ``dense`` (a count of new activities is: any useful plan
        breaks some of its terms) are asked for at once with all their terms kept, then all
        but the last of them: one check that usually succeeds.  The rest go group by group:
        all terms kept (one check with assumptions), else a linear search from the current
        model's cost.  A level held at cost 0 is held by assumptions, other levels by a guarded
        pseudo-Boolean bound.
        """
        groups = list(order) if order is not None else list(self.problem._soft_groups)
        groups += [g for g in self.problem._soft_groups if g not in groups]
        dense = set(dense)
        groups = [g for g in groups if self.groups.get(g)]
        easy = [g for g in groups if g not in dense]
        for prefix in (easy, easy[:-1]):
            if len(prefix) < 2:
                continue
            keep = [self._neg(n) for g in prefix for _, n in self.groups[g]]
            answer = self._check(keep)
            if answer == z3.unknown:
                return self._fail()
            if answer == z3.sat:
                self.model = self.solver.model()
                self._guards.extend(keep)
                groups = [g for g in groups if g not in prefix]
                break
        for group in groups:
            terms = self.groups[group]
            if group not in dense:
                keep = [self._neg(n) for _, n in terms]
                answer = self._check(keep)
                if answer == z3.unknown:
                    return self._fail()
                if answer == z3.sat:
                    self.model = self.solver.model()
                    self._guards.extend(keep)
                    continue
            if self.model is None:
                if self._check() != z3.sat:
                    return self._fail()
                self.model = self.solver.model()
            cost = self._cost(terms)
            while cost > 0:
                bound = self._guarded(_pb_le(terms, cost - 1))
                answer = self._check([bound], proof=group in dense)
                if answer == z3.sat:
                    self.model = self.solver.model()
                    cost = self._cost(terms)
                    continue
                if answer == z3.unknown and self.timed_out:
                    return self._fail()
                break
            # hold this level at its optimum while the next ones are optimised
            if cost == 0:
                self._guards.extend(self._neg(n) for _, n in terms)
            else:
                self._guards.append(self._guarded(_pb_le(terms, cost)))
        if self.model is None:
            if self._check() != z3.sat:
                return self._fail()
            self.model = self.solver.model()
        return self.optimal

    def relax(self) -> None:
        """Take back the bounds of :meth:`minimize_groups` and :meth:`improve`."""
        self._guards = []

    def improve(self, bound: str) -> bool:
        """Try to satisfy ``bound`` too; keep it (and the new model) if possible."""
        if self.timed_out:
            return False
        guard = self._guarded(bound)
        answer = self._check([guard], proof=True)
        if answer == z3.sat:
            self.model = self.solver.model()
            self._guards.append(guard)
            return True
        if answer == z3.unknown:
            self.optimal = False
        return False

    def add(self, expr: str) -> None:
        """Add a hard constraint for good (a lazily found conflict)."""
        self.solver.from_string(f"(assert {expr})")

    def result(self, decode: Iterable[str] | None = None) -> SmtResult:
        """The current model, decoded (once per model)."""
        if self._decoded is not None and self._decoded[0] is self.model and decode is None:
            res = self._decoded[1]
            res.optimal = self.optimal and not self.timed_out
            return res
        res = SmtResult(
            status="sat" if self.model is not None else "unknown", build_seconds=self.build_seconds
        )
        if self.model is None:
            return res
        res.has_model = True
        res.optimal = self.optimal and not self.timed_out
        _decode(self.model, res, self.problem._ints, self.problem._bools, decode)
        if decode is None:
            self._decoded = (self.model, res)
        return res


def _pb_le(terms: Sequence[tuple[int, str]], bound: int) -> str:
    weights = " ".join(str(w) for w, _ in terms)
    names = " ".join(n for _, n in terms)
    return f"((_ pble {bound} {weights}) {names})"


_DEFINE = re.compile(r"\(define-fun (\S+) \(\) (Int|Bool)\s+(\(- \d+\)|\d+|true|false)\)")


def _decode(
    model: Any,
    result: SmtResult,
    ints: Sequence[str],
    bools: Sequence[str],
    only: Iterable[str] | None,
) -> None:
    """Read integer and Boolean constants from a model (absent ones get 0 / False).

    The model is read from its SMT-LIB text in one call: going through Z3's Python objects
    cost about 0.1 ms per constant, more than solving a small network.
    """
    values: dict[str, str] = {}
    for name, _sort, value in _DEFINE.findall(model.sexpr()):
        values[name] = value
    wanted = set(only) if only is not None else None
    for name in ints:
        if wanted is not None and name not in wanted:
            continue
        v = values.get(name)
        if v is None:
            result.ints[name] = 0
        elif v.startswith("(-"):
            result.ints[name] = -int(v[3:-1])
        else:
            result.ints[name] = int(v)
    for name in bools:
        if wanted is not None and name not in wanted:
            continue
        result.bools[name] = values.get(name) == "true"
