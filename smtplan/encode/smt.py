"""Write an SMT problem as SMT-LIB 2 text, solve it with Z3, decode the answer.

Why text: building terms through Z3's Python API costs more than solving small networks (measured
here: ``from_string`` was 4-10x cheaper), so encoders write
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
    """Fresh Z3 contexts with a solver ready in each, made ahead of time on a worker thread.

    Why fresh: Z3's choices among equally good answers depend on the order in which terms were
    created in its context, so a context shared across solves lets earlier plans change later
    ones (the same problem gave different, equally good plans).  Why ahead: making a context
    costs 2-7 ms and the first solver and parse in it another 1 ms, as much as planning a
    trial; Z3 releases the interpreter lock while it works, so the cost hides behind the
    planner's own Python.  The same worker frees what finished solves leave behind (freeing a
    solver and its context on the planner's thread made a hospital step 2.5 ms slower), after
    the next spare is made, so that :meth:`take` seldom waits.  Every spare is made the same
    way, so the answers stay the same.  Forking waits until the worker is idle and the child
    starts afresh, so the pool is safe under ``multiprocessing``.
    """

    def __init__(self) -> None:
        self.reset()

    @staticmethod
    def _fresh() -> tuple[z3.Context, Any]:
        ctx = z3.Context()
        solver = z3.SimpleSolver(ctx=ctx)
        solver.set("smt.arith.solver", 1)
        _no_ctrl_c(solver)
        solver.from_string("(assert true)")  # sets up the solver's parser
        return ctx, solver

    def _run(self) -> None:
        """The worker: make a spare when asked (first), free what was handed over (then).

        Whatever happens in Z3, the flags are reset and waiters woken, so a failure here
        costs a synchronous context in :meth:`take`, never a hang.
        """
        cond = self._cond
        while True:
            with cond:
                while not self._make and not self._trash:
                    cond.wait()
                make = self._make
                trash: list[Any] = []
                if not make:
                    trash, self._trash = self._trash, []
                self._busy = True
            spare = None
            try:
                if make:
                    spare = self._fresh()
                else:
                    trash.clear()  # the last references: Z3 frees them here, off the planner
            except Exception:  # pragma: no cover - e.g. Z3 out of memory; take() makes its own
                spare = None
            finally:
                with cond:
                    if make:
                        self._spare, self._make = spare, False
                    self._busy = False
                    cond.notify_all()
            del spare

    def take(self) -> tuple[z3.Context, Any]:
        """A context that no solve has used, with a difference-logic ``SimpleSolver`` in it;
        asks the worker for the next one."""
        # (a fork that bypassed os.fork's hooks, e.g. from C code, is caught here)
        if self._pid != os.getpid():
            self.reset()
        cond = self._cond
        with cond:
            self._start()
            while self._make:  # the spare is being made
                cond.wait()
            spare, self._spare = self._spare, None
            self._make = True
            cond.notify_all()
        return spare if spare is not None else self._fresh()

    def dispose(self, *objects: Any) -> None:
        """Free ``objects`` (Z3 objects of one finished solve) on the worker.

        The caller hands over its last references: nothing of their context may be used on
        this thread afterwards, since a Z3 context is not safe to use from two threads.
        """
        if self._pid != os.getpid():
            self.reset()
        with self._cond:
            self._start()
            self._trash.extend(objects)
            self._cond.notify_all()

    def _start(self) -> None:
        """Start the worker if there is none (called with the lock held)."""
        if self._worker is None:
            self._worker = threading.Thread(target=self._run, name="z3-contexts", daemon=True)
            self._worker.start()

    def before_fork(self) -> None:
        """Wait until the worker is idle (a child must not inherit a half-made context)."""
        with self._cond:
            while self._make or self._trash or self._busy:
                self._cond.wait()

    def reset(self) -> None:
        """Start afresh (also in a forked child, where the worker did not survive)."""
        self._cond = threading.Condition()
        self._spare: tuple[z3.Context, Any] | None = None
        self._make = False  # a spare is asked for or being made
        self._trash: list[Any] = []
        self._busy = False
        self._worker: threading.Thread | None = None
        self._pid = os.getpid()


_CONTEXTS = _Contexts()
os.register_at_fork(before=_CONTEXTS.before_fork, after_in_child=_CONTEXTS.reset)


_UNBOUNDED = 4294967295  # Z3's default for smt.max_conflicts and timeout


def _no_ctrl_c(solver: Any) -> None:
    """Leave SIGINT to Python.

    With its ``ctrl_c`` option Z3 swaps in its own SIGINT handler for each check and puts the
    previous one back after it; two threads checking at once (the planner's and the context
    pool's worker) can put back Z3's handler for good, after which Ctrl-C no longer reaches
    Python (a run under ``--realtime`` then ignored it).  Without it a Ctrl-C is raised as
    soon as the running check returns (planning checks take milliseconds).
    """
    solver.set("ctrl_c", False)


def _raise_if_interrupted(reason: str) -> None:
    """Turn a check that Ctrl-C cancelled back into the KeyboardInterrupt it was.

    Z3 catches SIGINT while it checks (its ``ctrl_c`` option) and answers ``unknown``
    (``canceled``): the interrupt stops the check at once, but Python never sees it, so
    ``smtplan run`` went on as after a time-out and Ctrl-C was lost.
    """
    if reason == "canceled":
        raise KeyboardInterrupt


def _bool_const(ref: Any, bool_sort: Any, name: str) -> Any:
    """A Boolean constant as a raw C-API handle holding one reference (freed with its
    context): cheaper than Z3's Python objects, whose making and checking cost more than
    the small checks of a planning step."""
    ast = z3.Z3_mk_const(ref, z3.Z3_mk_string_symbol(ref, name), bool_sort)
    z3.Z3_inc_ref(ref, ast)
    return ast


_TIMEOUT_SLACK_MS = 10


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
        ctx, spare = _CONTEXTS.take()  # fresh per solve: the same input, the same answer
        solver = spare
        if use_opt:
            solver = z3.Optimize(ctx=ctx)
            solver.set("smt.arith.solver", 1)
            _no_ctrl_c(solver)
        result = self._solve_in(ctx, solver, t0, timeout_ms, use_opt, minimize_core, decode)
        # every other Z3 object of the context is gone with _solve_in's frame (on an
        # exception they stay referenced by the traceback and are freed here, as usual)
        _CONTEXTS.dispose(solver, spare, ctx)
        del solver, spare, ctx
        return result

    def _solve_in(
        self,
        ctx: z3.Context,
        solver: Any,
        t0: float,
        timeout_ms: int | None,
        use_opt: bool,
        minimize_core: bool,
        decode: Iterable[str] | None,
    ) -> SmtResult:
        if timeout_ms is not None:
            solver.set("timeout", max(1, int(timeout_ms)))
        if minimize_core:
            solver.set("smt.core.minimize", True)
        solver.from_string(self.text(with_objectives=use_opt))
        if use_opt:
            assumptions = [z3.Bool(lit, ctx) for lit in self._tracks]
            t1 = time.perf_counter()
            answer = solver.check(*assumptions)
        else:
            # tracked literals and the check straight through Z3's C API: for the 30,000
            # tracked constraints of a 10,000-point network the Python objects cost 0.6 s to
            # make and the wrapper's checks of them 0.3 s, a third of solving
            ref = ctx.ref()
            bool_sort = z3.Z3_mk_bool_sort(ref)
            array = (z3.Ast * len(self._tracks))()
            for i, lit in enumerate(self._tracks):
                array[i] = _bool_const(ref, bool_sort, lit)
            t1 = time.perf_counter()
            answer = z3.CheckSatResult(
                z3.Z3_solver_check_assumptions(ref, solver.solver, len(self._tracks), array)
            )
        t2 = time.perf_counter()
        result = SmtResult(status=str(answer), build_seconds=t1 - t0, seconds=t2 - t1)
        if answer == z3.unsat:
            result.core = tuple(self._tracks[str(c)] for c in solver.unsat_core())
            return result
        if answer == z3.unknown:
            result.reason = solver.reason_unknown()
            _raise_if_interrupted(result.reason)
        try:
            model = solver.model()
        except z3.Z3Exception:
            return result
        result.has_model = True
        result.optimal = answer == z3.sat
        if answer == z3.unknown and not use_opt:
            result.has_model = False
            return result
        _decode(model.sexpr(), result, self._ints, self._bools, decode)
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
        self._timeout_set = _UNBOUNDED  # the solver's timeout parameter (ms)
        self.deadline = (time.perf_counter() + timeout_ms / 1000.0) if timeout_ms else None
        t0 = time.perf_counter()
        # fresh, so that the same problem gets the same answer
        self.ctx, self.solver = _CONTEXTS.take()
        # literals and models are raw handles of Z3's C API, each holding one reference: the
        # Python objects cost more to make and check than the small checks themselves
        self._ref = self.solver.ctx.ref()
        self._s = self.solver.solver
        self._bool = z3.Z3_mk_bool_sort(self._ref)
        lines = [problem.text(with_objectives=False)]
        self.groups: dict[str, list[tuple[int, str]]] = {}
        for i, (group, expr, weight) in enumerate(problem._soft_terms):
            name = f"sv{i}"
            lines.append(f"(declare-const {name} Bool)")
            lines.append(f"(assert (or {expr} {name}))")  # sv_i: the soft term is broken
            self.groups.setdefault(group, []).append((weight, name))
        self.solver.from_string("\n".join(lines))
        self.build_seconds = time.perf_counter() - t0
        self._model: Any = None
        self._lits: dict[str, Any] = {}
        self._negs: dict[str, Any] = {}
        self._guards: list[Any] = []  # the bounds in force (assumed in every check)
        self._nguards = 0
        self._decoded: tuple[Any, SmtResult] | None = None
        self.optimal = True
        self.checks = 0
        self.timed_out = False

    @property
    def has_model(self) -> bool:
        """Whether a model has been found (and not forgotten)."""
        return self._model is not None

    def forget_model(self) -> None:
        """Drop the current model (before re-optimising from scratch)."""
        self._set_model(None)

    def _set_model(self, model: Any) -> None:
        # a raw handle holding one reference; the previous one is released
        if self._model is not None:
            z3.Z3_model_dec_ref(self._ref, self._model)
        self._model = model

    def _take_model(self) -> None:
        model = z3.Z3_solver_get_model(self._ref, self._s)
        z3.Z3_model_inc_ref(self._ref, model)
        self._set_model(model)

    def _check(self, extra: Sequence[Any] = (), *, proof: bool = False) -> Any:
        """Check under the guards and ``extra``; a ``proof`` check is bounded in effort."""
        self._open()
        limited = proof and self.proof_conflicts is not None
        if limited != self._limited:
            self.solver.set("smt.max_conflicts", self.proof_conflicts if limited else _UNBOUNDED)
            self._limited = limited
        if self.deadline is not None:
            left = int((self.deadline - time.perf_counter()) * 1000)
            if left <= 0:
                self.timed_out = True
                return z3.unknown
            # the parameter is set again only when it is 10 ms longer than the time left
            # (each set costs as much as a small check), so a check overruns by at most that
            if left + _TIMEOUT_SLACK_MS < self._timeout_set:
                self._timeout_set = max(1, left)
                self.solver.set("timeout", self._timeout_set)
        self.checks += 1
        lits = [*self._guards, *extra]
        array = (z3.Ast * len(lits))(*lits)
        answer = z3.CheckSatResult(
            z3.Z3_solver_check_assumptions(self._ref, self._s, len(lits), array)
        )
        if answer == z3.unknown:
            reason = self.solver.reason_unknown()
            _raise_if_interrupted(reason)
            if limited and reason == "max-conflicts-reached":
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
        """The model's cost of ``terms`` (the weights of the broken ones)."""
        ref, m, out = self._ref, self._model, (z3.Ast * 1)()
        total = 0
        for w, name in terms:
            # the value is read at once, before another call may free it
            if (
                z3.Z3_model_eval(ref, m, self._lit(name), True, out)
                and z3.Z3_get_bool_value(ref, out[0]) == z3.Z3_L_TRUE
            ):
                total += w
        return total

    def _neg(self, name: str) -> Any:
        lit = self._negs.get(name)
        if lit is None:
            lit = self._negs[name] = z3.Z3_mk_not(self._ref, self._lit(name))
            z3.Z3_inc_ref(self._ref, lit)
        return lit

    def _lit(self, name: str) -> Any:
        lit = self._lits.get(name)
        if lit is None:
            self._open()
            lit = self._lits[name] = _bool_const(self._ref, self._bool, name)
        return lit

    def _open(self) -> None:
        if self.solver is None:
            raise RuntimeError("this session is closed (its Z3 context is freed)")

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
        pseudo-Boolean bound.  Checks whose answer is already known are skipped: keeping the
        last easy group when the first check failed, and a bound below the group's smallest
        weight once cost 0 has failed (each check costs 0.1-0.3 ms on the hospital).
        """
        groups = list(order) if order is not None else list(self.problem._soft_groups)
        groups += [g for g in self.problem._soft_groups if g not in groups]
        dense = set(dense)
        groups = [g for g in groups if self.groups.get(g)]
        easy = [g for g in groups if g not in dense]
        unkept: str | None = None  # a group known not to be keepable at cost 0
        for prefix in (easy, easy[:-1]):
            if len(prefix) < 2:
                continue
            keep = [self._neg(n) for g in prefix for _, n in self.groups[g]]
            answer = self._check(keep)
            if answer == z3.unknown:
                return self._fail()
            if answer == z3.sat:
                self._take_model()
                self._guards.extend(keep)
                groups = [g for g in groups if g not in prefix]
                if prefix is not easy:
                    unkept = easy[-1]  # all of easy failed where all but it succeeded
                break
        for group in groups:
            terms = self.groups[group]
            if group not in dense and group != unkept:
                keep = [self._neg(n) for _, n in terms]
                answer = self._check(keep)
                if answer == z3.unknown:
                    return self._fail()
                if answer == z3.sat:
                    self._take_model()
                    self._guards.extend(keep)
                    continue
            if self._model is None:
                if self._check() != z3.sat:
                    return self._fail()
                self._take_model()
            cost = self._cost(terms)
            # below the smallest weight only cost 0 is left, which was just found impossible
            floor = min(w for w, _ in terms) if group not in dense else 0
            while cost > 0 and cost - 1 >= floor:
                bound = self._guarded(_pb_le(terms, cost - 1))
                answer = self._check([bound], proof=group in dense)
                if answer == z3.sat:
                    self._take_model()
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
        if self._model is None:
            if self._check() != z3.sat:
                return self._fail()
            self._take_model()
        return self.optimal

    def close(self) -> None:
        """End the session: its Z3 objects are freed on the pool's thread (0.4 ms saved).

        The session cannot be used afterwards, and nothing obtained from its solver may be
        kept (results are decoded into plain Python values, so nothing is).
        """
        if self.solver is None:
            return
        # the raw handles need no release of their own: deleting the context frees them
        _CONTEXTS.dispose(self.solver, self.ctx)
        self._model = self.solver = self.ctx = self._ref = self._s = None
        self._lits, self._negs, self._guards, self._decoded = {}, {}, [], None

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
            self._take_model()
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
        if self._decoded is not None and self._decoded[0] is self._model and decode is None:
            res = self._decoded[1]
            res.optimal = self.optimal and not self.timed_out
            return res
        res = SmtResult(
            status="sat" if self._model is not None else "unknown", build_seconds=self.build_seconds
        )
        if self._model is None:
            return res
        res.has_model = True
        res.optimal = self.optimal and not self.timed_out
        _decode(
            z3.Z3_model_to_string(self._ref, self._model),
            res,
            self.problem._ints,
            self.problem._bools,
            decode,
        )
        if decode is None:
            self._decoded = (self._model, res)
        return res


def _pb_le(terms: Sequence[tuple[int, str]], bound: int) -> str:
    weights = " ".join(str(w) for w, _ in terms)
    names = " ".join(n for _, n in terms)
    return f"((_ pble {bound} {weights}) {names})"


_DEFINE = re.compile(r"\(define-fun (\S+) \(\) (Int|Bool)\s+(\(- \d+\)|\d+|true|false)\)")


def _decode(
    model: str,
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
    for name, _sort, value in _DEFINE.findall(model):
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
