"""Solve SMT problems built from typed terms with Z3, and decode the answers.

Problems are made of the terms of :mod:`smtplan.encode.terms` and reach Z3 as SMT-LIB text:
building terms through Z3's Python API costs more than solving small networks (measured here:
``from_string`` was 4-10x cheaper), so the problem is printed once and Z3 parses it.  Time
points are integers and every solver is configured for difference logic
(``smt.arith.solver=1``, Bellman-Ford based), which keeps networks of thousands of points fast;
with Z3's default arithmetic a 1,000-point network took over a minute.

Answers come back as plain Python: an :class:`SmtResult` holds the value of every variable
asked for, read from Z3's model through its C API (never by parsing printed text), keyed by the
variables themselves.  Tracked assertions (``track``) are guarded by a fresh Boolean passed as
an assumption, so an unsat core lists their labels.  Soft constraints (``soft``) and
objectives make the problem an optimisation, solved with ``Optimize``, or with the cheaper
incremental :class:`Session`; groups of soft constraints are optimised lexicographically.
Nothing of Z3 leaves this package.
"""

from __future__ import annotations

import copy
import ctypes
import os
import threading
import time
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any, overload

import z3

from smtplan.core.memory import keep_freed_memory
from smtplan.core.settings import Settings
from smtplan.encode.terms import (
    RESERVED,
    TRUE,
    BoolTerm,
    BoolVar,
    Implies,
    IntVar,
    Printer,
    Var,
)

__all__ = ["Session", "SmtProblem", "SmtResult", "SmtStatus", "SolverCache"]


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

    _cond: threading.Condition
    _spare: tuple[z3.Context, Any] | None
    _make: bool  # a spare is asked for or being made
    _trash: list[Any]
    _busy: bool
    _worker: threading.Thread | None
    _pid: int

    def __init__(self) -> None:
        self.reset()

    @staticmethod
    def _fresh() -> tuple[z3.Context, Any]:
        ctx = z3.Context()
        solver = z3.SimpleSolver(ctx=ctx)
        # in one call: each is a round of the interpreter lock for this worker thread, which
        # waits for it while the planner's thread runs Python
        solver.set(*_SOLVER_PARAMS)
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
        """Start the worker if there is none (called with the lock held); the first time in a
        process, keep freed memory for the next contexts (:mod:`smtplan.core.memory`)."""
        if self._worker is None:
            keep_freed_memory()
            worker = threading.Thread(target=self._run, name="z3-contexts", daemon=True)
            self._worker = worker
            worker.start()

    def before_fork(self) -> None:
        """Wait until the worker is idle (a child must not inherit a half-made context)."""
        with self._cond:
            while self._make or self._trash or self._busy:
                self._cond.wait()

    def reset(self) -> None:
        """Start afresh (also in a forked child, where the worker did not survive)."""
        self._cond = threading.Condition()
        self._spare = None
        self._make = False
        self._trash = []
        self._busy = False
        self._worker = None
        self._pid = os.getpid()


_CONTEXTS = _Contexts()
os.register_at_fork(before=_CONTEXTS.before_fork, after_in_child=_CONTEXTS.reset)


_UNBOUNDED = 4294967295  # Z3's default for smt.max_conflicts and timeout
#: how much longer than the time left a check's limit may be (the larger of the two): Z3's
#: limit is set again only beyond that, each set costing about 0.07 ms (with the 10 ms alone it
#: was set again at every check after 10 ms of solving: a fresh solve of testSimplePlanner with
#: 64 robots set Z3's parameters 4 times, now 2)
_TIMEOUT_SLACK_MS = 10
_TIMEOUT_SLACK_SHARE = 0.01


#: the parameters of every solver of the pool: difference logic; no propagation of values in
#: Z3's preprocessing of the assertions (on testSimplePlanner's problem it was a quarter of a
#: fresh solver's first check; over the closed loop of a hospital of 64 children and 8 robots,
#: Z3's work counter says 9% less for the kept solver; no answer of the paper's trials changed);
#: SIGINT left to Python (see :func:`_no_ctrl_c`); the time limit of a planning step by default
#: (:data:`_PRESET_TIMEOUT_MS`), so that a session with that limit need not set it again (a
#: set costs about 0.07 ms, 1% of a fresh solve of the paper's trial 2)
_PRESET_TIMEOUT_MS = Settings().timeout_ms
_SOLVER_PARAMS = (
    "smt.arith.solver",
    1,
    "smt.propagate_values",
    False,
    "ctrl_c",
    False,
    "timeout",
    _PRESET_TIMEOUT_MS,
)


def _no_ctrl_c(solver: Any) -> None:
    """Leave SIGINT to Python.

    With its ``ctrl_c`` option Z3 swaps in its own SIGINT handler for each check and puts the
    previous one back after it; two threads checking at once (the planner's and the context
    pool's worker) can put back Z3's handler for good, after which Ctrl-C no longer reaches
    Python (a run under ``--realtime`` then ignored it).  Without it a Ctrl-C is raised as
    soon as the running check returns (planning checks take milliseconds).
    """
    solver.set("ctrl_c", False)


def _model(ref: Any, solver: Any, get: Callable[[Any, Any], Any] | None = None) -> Any:
    """The solver's model (a raw handle, not yet referenced: ``get`` is Z3's call that
    makes it; default ``Z3_solver_get_model``), built without compaction.

    Z3 compacts every model it hands out (``model.compact``, a global parameter read when
    the model is asked for), merging and pruning the interpretations of all the constants in
    the context: in a solver kept across the steps of a run, which holds the retired
    assertions' constants too, that was three quarters of the model's cost (1.3 ms of
    1.7 on a medication round; half of 0.35 ms in a fresh solver).  The values of the
    problem's variables are the same either way.  The parameter is switched off for this one
    call and put back as it was (a model another thread asks for meanwhile is uncompacted
    too, with the same values).
    """
    out = (ctypes.c_char_p * 1)()
    before = out[0] if z3.Z3_global_param_get(_COMPACT, out) else None
    z3.Z3_global_param_set(_COMPACT, "false")
    try:
        return (get or z3.Z3_solver_get_model)(ref, solver)
    finally:
        z3.Z3_global_param_set(_COMPACT, before.decode() if before else "true")


_COMPACT = "model.compact"


class SmtStatus(StrEnum):
    """Z3's answer to a check."""

    SAT = "sat"
    UNSAT = "unsat"
    UNKNOWN = "unknown"  # a time limit (or a bound on the effort) was reached


def _status(answer: z3.CheckSatResult) -> SmtStatus:
    if answer == z3.sat:
        return SmtStatus.SAT
    return SmtStatus.UNSAT if answer == z3.unsat else SmtStatus.UNKNOWN


@dataclass
class SmtResult:
    """The decoded answer of one solve.

    ``status`` says what Z3 found (with :attr:`SmtStatus.UNKNOWN` after a time limit, the best
    model found so far, if any: ``has_model``, and ``optimal`` is False).  ``values`` holds the
    value of every variable decoded from the model; ``result[var]`` reads one (a variable the
    model leaves free reads 0 or False).  ``core`` lists the labels of the tracked assertions
    of an unsat core.
    """

    status: SmtStatus
    values: dict[Var, int | bool] = field(default_factory=dict)
    core: tuple[Any, ...] = ()
    optimal: bool = False
    has_model: bool = False
    reason: str = ""
    seconds: float = 0.0
    build_seconds: float = 0.0

    @property
    def sat(self) -> bool:
        return self.status is SmtStatus.SAT

    @overload
    def __getitem__(self, var: IntVar) -> int: ...

    @overload
    def __getitem__(self, var: BoolVar) -> bool: ...

    def __getitem__(self, var: Var) -> int | bool:
        value = self.values.get(var)
        if value is None:
            return 0 if isinstance(var, IntVar) else False
        return value


def _bare(wrapper: Callable[..., Any]) -> Callable[..., Any]:
    """The C function a z3py wrapper calls (the wrapper itself where it holds none)."""
    defaults = getattr(wrapper, "__defaults__", None) or ()
    inner = getattr(defaults[-1], "f", None) if defaults else None
    return inner if callable(inner) else wrapper


class _CFunctions:
    """The bare C functions behind z3py's wrappers, for the model reader's inner loop.

    Each generated wrapper (``z3.Z3_model_eval`` ...) makes a second foreign call after the
    first, to read Z3's error code: on a model of 1,195 variables that was 2.9 ms of the
    reader's 9.6.  The wrapper holds its C function as the ``f`` of its last default
    argument; where a binding lacks it, the wrapper itself is used.  :meth:`check` raises
    what the wrappers would (the error of the last call).
    """

    def __init__(self) -> None:
        self.model_eval = _bare(z3.Z3_model_eval)
        self.get_bool_value = _bare(z3.Z3_get_bool_value)
        self.get_numeral_int64 = _bare(z3.Z3_get_numeral_int64)
        self.mk_const = _bare(z3.Z3_mk_const)
        self.mk_string_symbol = _bare(z3.Z3_mk_string_symbol)
        self.inc_ref = _bare(z3.Z3_inc_ref)

    @staticmethod
    def check(ref: Any) -> None:
        """Raise Z3's error of the last call on context ``ref``, if any."""
        code = z3.Z3_get_error_code(ref)
        if code != z3.Z3_OK:
            raise z3.Z3Exception(z3.Z3_get_error_msg(ref, code))


_C = _CFunctions()


#: a decode of at least this many Booleans, asked for again, is packed (see _Pack)
PACK_MIN = 16


class _Pack:
    """The values of many Booleans read in one evaluation instead of one each.

    The Booleans are packed into one integer term, a sum of ``(ite b_i 2**i 0)`` parsed from
    SMT-LIB text over the constants the problem declared, whose value gives them all at once.
    Each ``Z3_model_eval`` costs 2-5 us however small its term, and a sum of 76 terms cost
    15 us to evaluate: on a medication round a step decodes its 130 variables four times.
    Integers are still read one by one: a packed integer term needs a check that every value
    fits its slot, and that check cost as much as the reads it saves.
    """

    def __init__(self, reader: _Reader, names: Sequence[tuple[Var, str]]) -> None:
        self.reader = reader
        self.key = tuple(n for _, n in names)
        self.bools = [v for v, _ in names]
        ref = reader.ref
        decls = "".join(f"(declare-const {n} Bool)" for _, n in names)
        terms = " ".join(f"(ite {n} {1 << i} 0)" for i, (_, n) in enumerate(names))
        vector = z3.Z3_parse_smtlib2_string(
            ref, f"{decls}(assert (= 0 (+ 0 {terms})))", 0, None, None, 0, None, None
        )
        z3.Z3_ast_vector_inc_ref(ref, vector)
        try:
            eq = z3.Z3_ast_vector_get(ref, vector, 0)
            self.term: Any = z3.Z3_get_app_arg(ref, z3.Z3_to_app(ref, eq), 1)
            z3.Z3_inc_ref(ref, self.term)  # held until released or the context is freed
        finally:
            z3.Z3_ast_vector_dec_ref(ref, vector)

    def release(self) -> None:
        """Drop the term's reference (the pack is no longer used)."""
        if self.term is not None:
            z3.Z3_dec_ref(self.reader.ref, self.term)
            self.term = None

    def read(self, model: Any) -> dict[Var, bool] | None:
        """The values in ``model`` (None: Z3 could not evaluate the term)."""
        ref, out = self.reader.ref, self.reader._out
        if self.term is None or not z3.Z3_model_eval(ref, model, self.term, True, out):
            return None
        number = int(z3.Z3_get_numeral_string(ref, out[0]))
        values: dict[Var, bool] = {}
        for var in self.bools:
            values[var] = bool(number & 1)
            number >>= 1
        return values


class _Reader:
    """Values of variables in Z3 models, through the C API (one context).

    Each variable's constant is made once (a raw handle holding one reference, freed with
    its context) and evaluated in every model asked about: cheaper than printing the model
    and much cheaper than Z3's Python objects (about 0.1 ms per constant).  The calls go to
    the bare C functions (:data:`_C`): a fresh solve of testSimplePlanner with 64 robots read
    its 1,195 variables in 6.7 ms instead of 9.6.  The same large set of variables asked for
    again is read through a :class:`_Pack`.
    """

    def __init__(self, ref: Any) -> None:
        self.ref = ref
        self._sorts: dict[bool, Any] = {}  # made when first needed (after the problem is
        # parsed: making the integer sort first cost a millisecond more per solve)
        self._asts: dict[str, Any] = {}
        self._out = (z3.Ast * 1)()
        self._value = ctypes.c_int64()
        self._last: tuple[str, ...] | None = None  # the names of the last large decode
        self._pack: _Pack | None = None

    def const(self, name: str, integer: bool = False) -> Any:
        """The constant ``name`` (Boolean unless ``integer``)."""
        ast = self._asts.get(name)
        if ast is None:
            sort = self._sorts.get(integer)
            if sort is None:
                make = z3.Z3_mk_int_sort if integer else z3.Z3_mk_bool_sort
                sort = self._sorts[integer] = make(self.ref)
            ref = self.ref
            ast = _C.mk_const(ref, _C.mk_string_symbol(ref, name.encode()), sort)
            _C.inc_ref(ref, ast)
            self._asts[name] = ast
        return ast

    def is_true(self, model: Any, ast: Any) -> bool:
        """Whether a Boolean term is true in ``model`` (read at once, before another call
        may free the value)."""
        out = self._out
        return bool(
            z3.Z3_model_eval(self.ref, model, ast, True, out)
            and z3.Z3_get_bool_value(self.ref, out[0]) == z3.Z3_L_TRUE
        )

    def read(self, model: Any, names: Iterable[tuple[Var, str]]) -> dict[Var, int | bool]:
        """The values of the variables (with their names) in ``model``, in their order."""
        names = names if isinstance(names, list) else list(names)
        bools = [(v, n) for v, n in names if not isinstance(v, IntVar)]
        packed = None
        if len(bools) >= PACK_MIN:
            key = tuple(n for _, n in bools)
            pack = self._pack
            if pack is None or pack.key != key:
                pack = None
                if self._last == key:  # asked for again: packed from now on
                    if self._pack is not None:
                        self._pack.release()
                    pack = self._pack = _Pack(self, bools)
                self._last = key
            if pack is not None:
                packed = pack.read(model)
        if packed is None:
            return self._read_each(model, names)
        ints = self._read_each(model, [(v, n) for v, n in names if isinstance(v, IntVar)])
        return {v: ints[v] if isinstance(v, IntVar) else packed[v] for v, _ in names}

    def _read_each(self, model: Any, names: Iterable[tuple[Var, str]]) -> dict[Var, int | bool]:
        """The values, one ``Z3_model_eval`` each (a value Z3 cannot give reads 0 or False).

        Through the bare C functions (:data:`_C`): the calls cannot fail on a model and the
        constants of its own context, and the error code is checked once at the end.
        """
        ref, out, value = self.ref, self._out, self._value
        pvalue = ctypes.byref(value)
        evaluate, const = _C.model_eval, self.const
        numeral, truth, true = _C.get_numeral_int64, _C.get_bool_value, z3.Z3_L_TRUE
        values: dict[Var, int | bool] = {}
        for var, name in names:
            if isinstance(var, IntVar):
                if evaluate(ref, model, const(name, True), True, out) and numeral(
                    ref, out[0], pvalue
                ):
                    values[var] = value.value
                else:
                    values[var] = 0
            else:
                values[var] = (
                    evaluate(ref, model, const(name), True, out) and truth(ref, out[0]) == true
                )
        _C.check(ref)
        return values


class _Solver:
    """A Z3 context with its difference-logic solver, and what sessions keep of it: the
    constants made through the C API and their negations, the parameters in force, the count
    of guard names used."""

    def __init__(self, ctx: z3.Context, solver: Any) -> None:
        self.ctx = ctx
        self.solver = solver
        self.ref = solver.ctx.ref()
        self.s = solver.solver
        self.reader = _Reader(self.ref)
        self.negs: dict[str, Any] = {}
        self.conflicts = _UNBOUNDED  # smt.max_conflicts in force
        self.timeout = _PRESET_TIMEOUT_MS  # timeout in force (ms)
        self.guards = 0  # names gd0, gd1, ... used
        self.guard_of: dict[str, str] = {}  # a guarded term's text -> its guard (kept solvers)
        self.used: set[str] = set()  # the guards of guard_of the current session used


#: sessions of a :class:`SolverCache` between two fresh solvers
REBUILD_SESSIONS = 500

#: assertions a :class:`SolverCache` has retired (and the bounds of finished sessions), beyond
#: which the next session starts a fresh solver: this many times the last problem's
#: assertions, and at least :data:`RETIRED_MIN`.  What is retired still costs Z3 work in every
#: check (its atoms are decided): on a medication round (380 assertions, one retired a step) a
#: step's Z3 work grew by half over 100 steps, and starting afresh (15 ms for the fresh
#: solver's first check) about every 70 steps paid; a trial of the hospital retires less and
#: starts afresh about every 120 steps (measured over 300 steps: a step's Z3 work 48,500 ->
#: 30,600 on the round, 4,100 -> 2,800 on trial 2, counted by Z3's resource counter)
RETIRED_FACTOR = 1
RETIRED_MIN = 200


class SolverCache:
    """One Z3 solver kept across the sessions of a run, so that a session parses and Z3
    internalises only what is new.

    Every assertion of a problem is kept under a guard literal named by its text: a later
    problem with the same assertion assumes the same guard.  Variables are declared once, by
    name; soft terms keep their literal by text.  What a session adds (bounds, lazily found
    constraints) is guarded and assumed by that session only, and kept by text for the next
    session.  An assertion the next problem does not have, a soft term it does not have and
    a guarded term the last session did not use are retired for good: their guard is
    asserted false (the soft term's literal true), so that Z3 never decides it again.  Left
    free, the retired guards were decided in every check (and their assertions often made to
    hold): on a medication round the decisions of a step grew from 1,200 to 4,300 over 110
    steps, and the step's checks took twice as long.  An assertion that comes back is parsed
    again under a new guard.  A session thus answers over exactly its problem, as a fresh
    solver would; which of several equally good answers it gives depends on the solver's
    history, which is itself a function of the problems given, so the same sequence of
    problems gets the same sequence of answers in every process.

    The solver is started afresh after :data:`REBUILD_SESSIONS` sessions, when the retired
    assertions outgrow the live ones (:data:`RETIRED_FACTOR`), and when a name changes sort:
    memory stays bounded and the rebuilds fall at the same sessions on every run.
    """

    def __init__(
        self,
        rebuild_sessions: int = REBUILD_SESSIONS,
        retired_factor: int = RETIRED_FACTOR,
        retired_min: int = RETIRED_MIN,
    ) -> None:
        self.rebuild_sessions = rebuild_sessions
        self.retired_factor = retired_factor
        self.retired_min = retired_min
        self._z: _Solver | None = None
        self.sessions = 0  # sessions of the current solver
        self.rebuilds = 0  # fresh solvers started (the first one included)
        self.parsed = 0  # assertions parsed, all in all
        self.reused = 0  # assertions found kept, all in all
        self._reset()

    def _reset(self) -> None:
        self._sorts: dict[str, bool] = {}  # declared name -> whether it is an integer
        self._guard: dict[str, str] = {}  # an assertion's text -> its guard's name
        self._soft: dict[tuple[str, int], str] = {}  # (soft term text, occurrence) -> literal
        self._names = 0  # names ka0, ka1, ... (guards) and sv0, sv1, ... (soft) used
        self._retired = 0  # assertions retired since the solver was started

    def session(
        self, problem: SmtProblem, timeout_ms: int | None, proof_conflicts: int | None = None
    ) -> Session:
        """A session over ``problem`` on the kept solver (see :class:`Session`)."""
        return Session(problem, timeout_ms, proof_conflicts, cache=self)

    def close(self) -> None:
        """Free the solver (a later session starts a fresh one).

        Here, not on the pool's thread as a fresh session's: the kept solver's memory was
        taken by the planner's thread, and freeing it on the other made the next steps of a
        run slower (5-6.5 ms against 3.3-4.3 after each rebuild, on trial 2).
        """
        self._z = None  # the last reference to the context: Z3 frees it here
        self._reset()

    def _stale(self, problem: SmtProblem) -> bool:
        if self._z is None or self.sessions >= self.rebuild_sessions:
            return True
        # the bounds and lazy constraints of finished sessions stay in the solver too
        retired = self._retired + len(self._guard) - len(problem._lines) + self._z.guards
        return retired > max(self.retired_min, self.retired_factor * len(problem._lines))

    def load(self, problem: SmtProblem) -> tuple[_Solver, list[Any], list[tuple[str, int, str]]]:
        """The kept solver with ``problem`` in it: the solver, the guards to assume, and the
        soft terms as (group, weight, literal).

        Raises
        ------
        ValueError
            If the problem writes equalities whole (a solver that has checked needs them
            split).
        """
        if problem.whole_equalities:
            raise ValueError("a kept solver needs a problem that splits its equalities")
        # soft terms are printed first: they declare what they use
        soft_text = problem.soft_texts()
        if self._stale(problem) or any(
            self._sorts.get(name, isinstance(var, IntVar)) != isinstance(var, IntVar)
            for var, name in problem._vars
        ):
            self.close()
            self._z = _Solver(*_CONTEXTS.take())
            self.sessions = 0
            self.rebuilds += 1
        z = self._z
        assert z is not None
        self.sessions += 1
        lines: list[str] = []
        sorts = self._sorts
        for var, name in problem._vars:
            if name not in sorts:
                is_int = isinstance(var, IntVar)
                sorts[name] = is_int
                lines.append(f"(declare-const {name} {'Int' if is_int else 'Bool'})")
        guards: list[str] = []
        kept = self._guard
        # what the problem does not have is retired first (in the order it was kept)
        live = set(problem._lines)
        for line in [line for line in kept if line not in live]:
            lines.append(f"(assert (not {kept.pop(line)}))")
            self._retired += 1
        live_soft = _occurrences(text for _, text, _ in soft_text)
        wanted = set(live_soft)
        for key in [key for key in self._soft if key not in wanted]:
            lines.append(f"(assert {self._soft.pop(key)})")
        for text in [text for text, name in z.guard_of.items() if name not in z.used]:
            lines.append(f"(assert (not {z.guard_of.pop(text)}))")
        z.used = set()
        for line in problem._lines:
            g = kept.get(line)
            if g is None:
                g = kept[line] = f"ka{self._names}"
                self._names += 1
                # the line is "(assert TERM)"
                lines.append(f"(declare-const {g} Bool)(assert (=> {g} {line[8:-1]}))")
                self.parsed += 1
            else:
                self.reused += 1
            guards.append(g)
        soft: list[tuple[str, int, str]] = []
        for (group, text, weight), key in zip(soft_text, live_soft, strict=True):
            known = self._soft.get(key)
            if known is not None:
                name = known
            else:
                name = self._soft[key] = f"sv{self._names}"
                self._names += 1
                # sv_i: the soft term is broken (free to be true: it needs no guard)
                lines.append(f"(declare-const {name} Bool)(assert (or {text} {name}))")
            soft.append((group, weight, name))
        if lines:
            z.solver.from_string("\n".join(lines))
        const = z.reader.const
        return z, [const(g) for g in guards], soft


def _occurrences(texts: Iterable[str]) -> list[tuple[str, int]]:
    """Each text with how many times it occurred before (soft terms are kept by both)."""
    seen: dict[str, int] = {}
    out = []
    for text in texts:
        k = seen[text] = seen.get(text, -1) + 1
        out.append((text, k))
    return out


class SmtProblem:
    """An SMT problem under construction: variables, assertions, soft terms, objectives.

    Variables are declared by :meth:`declare`, or when an assertion first uses them; the text
    declares them in that order.  Assertions are printed as they are added and kept as terms
    too (:attr:`assertions`).

    With ``whole_equalities`` the problem's own text (assertions and soft terms) writes an
    equality as ``=``, which a fresh solver parses whole before its first check: Z3 parses it
    faster than the two inequalities (on testSimplePlanner with 64 robots, 10 ms against
    16 ms).  Such a problem cannot be given to a :class:`SolverCache`, whose solver has
    checked before; terms printed for a session (:meth:`term_text`) are always split.
    """

    def __init__(self, *, whole_equalities: bool = False) -> None:
        self._printer = Printer(self._declared, whole_equalities)
        self._decls: list[str] = []
        self._vars: list[tuple[Var, str]] = []
        self._asserts: list[BoolTerm] = []
        self._lines: list[str] = []  # the assertions' text
        self._tracks: dict[str, Hashable] = {}  # tracking literal's name -> label
        self._label_lit: dict[Hashable, BoolVar] = {}
        self._soft: list[tuple[str, BoolTerm, int]] = []
        self._soft_groups: list[str] = []
        self._soft_text: list[tuple[str, str, int]] | None = None
        self._objectives: list[IntVar] = []
        self._internal = False

    # -- declarations -------------------------------------------------------------------------

    def _declared(self, var: Var, name: str) -> None:
        if var.kind in RESERVED and not self._internal:
            raise ValueError(f"variable kind {var.kind!r} is reserved for the SMT layer")
        self._vars.append((var, name))
        sort = "Int" if isinstance(var, IntVar) else "Bool"
        self._decls.append(f"(declare-const {name} {sort})")

    def declare(self, *variables: Var) -> None:
        """Declare variables (idempotent): the text declares them in this order."""
        name = self._printer.var
        for v in variables:
            name(v)

    def has(self, var: Var) -> bool:
        """Whether ``var`` is a variable of the problem."""
        return var in self._printer.names

    @property
    def variables(self) -> tuple[Var, ...]:
        """The variables, in the order they were declared."""
        return tuple(v for v, _ in self._vars)

    # -- assertions -----------------------------------------------------------------------------

    @property
    def assertions(self) -> tuple[BoolTerm, ...]:
        """The hard assertions so far (a tracked one as ``Implies(tracking literal, term)``)."""
        return tuple(self._asserts)

    def add(self, term: BoolTerm) -> None:
        """Assert ``term`` (skipping the trivial ``true``)."""
        if term is not TRUE:
            self._asserts.append(term)
            self._lines.append(f"(assert {self._printer.text(term)})")

    def with_assertion(self, index: int, term: BoolTerm) -> SmtProblem:
        """A copy of the problem with assertion ``index`` replaced by ``term``, which may use
        only the problem's variables (a later moment of one encoding differs in the assertion
        that fixes the moment); this problem is left as it is."""
        if not 0 <= index < len(self._asserts):
            raise IndexError(f"no assertion {index}: the problem has {len(self._asserts)}")
        out = copy.copy(self)
        out._printer = Printer(out._declared, self._printer.whole_equalities)
        out._printer.names = dict(self._printer.names)
        out._decls, out._vars = list(self._decls), list(self._vars)
        line = f"(assert {out._printer.text(term)})"
        if len(out._printer.names) != len(self._printer.names):
            raise ValueError("a replaced assertion may not use variables the problem lacks")
        out._asserts, out._lines = list(self._asserts), list(self._lines)
        out._asserts[index], out._lines[index] = term, line
        out._tracks, out._label_lit = dict(self._tracks), dict(self._label_lit)
        out._soft, out._soft_groups = list(self._soft), list(self._soft_groups)
        out._objectives = list(self._objectives)
        return out

    def track(self, term: BoolTerm, label: Hashable) -> BoolVar:
        """Assert ``term`` under the tracking literal of ``label``; return the literal.

        Assertions with equal labels share one literal, so a core names each label once.
        """
        lit = self._label_lit.get(label)
        if lit is None:
            lit = BoolVar("trk", (len(self._tracks),))
            self._internal = True
            try:
                self._tracks[self._printer.var(lit)] = label
            finally:
                self._internal = False
            self._label_lit[label] = lit
        if term is not TRUE:
            tracked = Implies(lit, term)
            self._asserts.append(tracked)
            self._lines.append(f"(assert {self._printer.text(tracked)})")
        return lit

    def soft(self, term: BoolTerm, weight: int, group: str = "soft") -> None:
        """Prefer ``term`` with ``weight`` (a positive integer) in lexicographic ``group``."""
        if weight <= 0 or term is TRUE:
            return
        if group not in self._soft_groups:
            self._soft_groups.append(group)
        self._soft.append((group, term, weight))
        self._soft_text = None

    def order_groups(self, groups: Sequence[str]) -> None:
        """Fix the lexicographic order of soft groups (earlier = more important).

        Groups not listed keep their order of first appearance, after the listed ones.
        """
        rest = [g for g in self._soft_groups if g not in groups]
        self._soft_groups = [*groups, *rest]

    @property
    def groups(self) -> tuple[str, ...]:
        """The soft groups, most important first."""
        return tuple(self._soft_groups)

    def minimize(self, var: IntVar) -> None:
        """Minimise an integer variable after every soft group."""
        self.declare(var)
        self._objectives.append(var)

    @property
    def optimizing(self) -> bool:
        return bool(self._soft or self._objectives)

    @property
    def size(self) -> tuple[int, int, int]:
        """(integer constants, Boolean constants, assertions): a measure of the problem."""
        ints = sum(1 for v, _ in self._vars if isinstance(v, IntVar))
        return ints, len(self._vars) - ints, len(self._asserts)

    # -- text --------------------------------------------------------------------------------

    @property
    def whole_equalities(self) -> bool:
        """Whether the problem's text writes equalities whole (see the class docstring)."""
        return self._printer.whole_equalities

    def term_text(self, term: BoolTerm) -> str:
        """The text of one term (declaring what it uses), for a solver that may have checked
        already: equalities split."""
        p = self._printer
        whole, p.whole_equalities = p.whole_equalities, False
        try:
            return p.text(term)
        finally:
            p.whole_equalities = whole

    def soft_texts(self) -> list[tuple[str, str, int]]:
        """The soft terms as (group, text, weight), in the order they were added: printed once
        (declaring what they use) and kept, also by a problem made :meth:`with_assertion`."""
        if self._soft_text is None:
            text = self._printer.text
            self._soft_text = [(g, text(t), w) for g, t, w in self._soft]
        return self._soft_text

    def text(self, with_objectives: bool = True) -> str:
        """The problem as one SMT-LIB string (soft terms and objectives only when
        ``with_objectives``)."""
        body: list[str] = []
        if with_objectives:
            rank = {g: i for i, g in enumerate(self._soft_groups)}
            text = self._printer.text
            # Z3 optimises soft groups lexicographically in the order they first appear
            soft = [
                f"(assert-soft {text(t)} :weight {w} :id {g})"
                for g, t, w in sorted(self._soft, key=lambda x: rank[x[0]])
            ]
            body = soft + [f"(minimize {self._printer.var(v)})" for v in self._objectives]
        return "\n".join(self._decls + self._lines + body)

    def names(self, variables: Iterable[Var] | None) -> list[tuple[Var, str]]:
        """The variables (default: all) with their names, for decoding."""
        if variables is None:
            return list(self._vars)
        known = self._printer.names
        return [(v, known[v]) for v in variables if v in known]

    # -- solving -------------------------------------------------------------------------------

    def solve(
        self,
        *,
        timeout_ms: int | None = None,
        optimize: bool | None = None,
        minimize_core: bool = False,
        decode: Iterable[Var] | None = None,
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
            Variables to read from the model (default: every variable).
        """
        t0 = time.perf_counter()
        use_opt = self.optimizing if optimize is None else optimize
        # a plain solver without Z3's tactic preprocessing: on difference logic it is the
        # same search, minus a few milliseconds of setup per check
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
        decode: Iterable[Var] | None,
    ) -> SmtResult:
        if timeout_ms is not None:
            solver.set("timeout", max(1, int(timeout_ms)))
        if minimize_core:
            solver.set("smt.core.minimize", True)
        solver.from_string(self.text(with_objectives=use_opt))
        reader = _Reader(ctx.ref())
        if use_opt:
            assumptions = [z3.Bool(lit, ctx) for lit in self._tracks]
            t1 = time.perf_counter()
            answer = solver.check(*assumptions)
        else:
            # tracked literals and the check straight through Z3's C API: for the 30,000
            # tracked constraints of a 10,000-point network the Python objects cost 0.6 s to
            # make and the wrapper's checks of them 0.3 s, a third of solving
            array = (z3.Ast * len(self._tracks))()
            for i, lit in enumerate(self._tracks):
                array[i] = reader.const(lit)
            t1 = time.perf_counter()
            answer = z3.CheckSatResult(
                z3.Z3_solver_check_assumptions(reader.ref, solver.solver, len(self._tracks), array)
            )
        t2 = time.perf_counter()
        result = SmtResult(status=_status(answer), build_seconds=t1 - t0, seconds=t2 - t1)
        if result.status is SmtStatus.UNSAT:
            result.core = tuple(self._tracks[str(c)] for c in solver.unsat_core())
            return result
        if result.status is SmtStatus.UNKNOWN:
            # "canceled" is the time limit: Z3 never sees SIGINT (see _no_ctrl_c), a Ctrl-C
            # is raised by Python as soon as the check returns
            result.reason = solver.reason_unknown()
            if not use_opt:
                return result
        get = z3.Z3_optimize_get_model if use_opt else z3.Z3_solver_get_model
        try:
            model = z3.ModelRef(
                _model(reader.ref, solver.optimize if use_opt else solver.solver, get), ctx
            )
        except z3.Z3Exception:
            return result
        result.has_model = True
        result.optimal = result.status is SmtStatus.SAT
        result.values = reader.read(model.model, self.names(decode))
        return result

    def session(
        self,
        timeout_ms: int | None = None,
        proof_conflicts: int | None = None,
        cache: SolverCache | None = None,
    ) -> Session:
        """An incremental solving session over the hard part (see :class:`Session`), on a
        fresh solver or on ``cache``'s kept one."""
        return Session(self, timeout_ms, proof_conflicts, cache=cache)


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

    ``checks`` counts the solver's checks.
    """

    def __init__(
        self,
        problem: SmtProblem,
        timeout_ms: int | None,
        proof_conflicts: int | None = None,
        cache: SolverCache | None = None,
    ) -> None:
        self.problem = problem
        self.proof_conflicts = proof_conflicts
        self.deadline = (time.perf_counter() + timeout_ms / 1000.0) if timeout_ms else None
        self._slack_ms = max(_TIMEOUT_SLACK_MS, int(_TIMEOUT_SLACK_SHARE * (timeout_ms or 0)))
        t0 = time.perf_counter()
        self.groups: dict[str, list[tuple[int, str]]] = {}
        self._cache = cache
        if cache is None:
            # fresh, so that the same problem gets the same answer
            z = _Solver(*_CONTEXTS.take())
            lines: list[str] = []
            for i, (group, text, weight) in enumerate(problem.soft_texts()):
                name = f"sv{i}"
                lines.append(f"(declare-const {name} Bool)")
                # sv_i: the soft term is broken
                lines.append(f"(assert (or {text} {name}))")
                self.groups.setdefault(group, []).append((weight, name))
            # the hard part is printed after the soft terms: it declares whatever they use
            z.solver.from_string("\n".join([problem.text(with_objectives=False), *lines]))
            self._base: list[Any] = []
        else:
            z, self._base, soft = cache.load(problem)
            for group, weight, name in soft:
                self.groups.setdefault(group, []).append((weight, name))
        self._z: _Solver | None = z
        self.ctx: z3.Context | None = z.ctx
        self.solver: Any = z.solver
        # literals and models are raw handles of Z3's C API, each holding one reference: the
        # Python objects cost more to make and check than the small checks themselves
        self._ref = z.ref
        self._s = z.s
        self._reader = z.reader
        self._negs = z.negs
        self.build_seconds = time.perf_counter() - t0
        self._model: Any = None
        # the bounds in force (assumed in every check): in a cached solver, first the guards
        # of the problem's assertions
        self._guards: list[Any] = list(self._base)
        self._decoded: tuple[Any, SmtResult] | None = None
        self.optimal = True
        self.checks = 0
        self.timed_out = False
        #: the cost each soft group reached in the last minimize_groups, and whether it is proven
        self.levels: dict[str, tuple[int, bool]] = {}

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
        model = _model(self._ref, self._s)
        z3.Z3_model_inc_ref(self._ref, model)
        self._set_model(model)

    def _check(self, extra: Sequence[Any] = (), *, proof: bool = False) -> Any:
        """Check under the guards and ``extra``; a ``proof`` check is bounded in effort."""
        self._open()
        z = self._z
        assert z is not None
        limited = proof and self.proof_conflicts is not None
        conflicts = (
            self.proof_conflicts if limited and self.proof_conflicts is not None else _UNBOUNDED
        )
        if conflicts != z.conflicts:
            self.solver.set("smt.max_conflicts", conflicts)
            z.conflicts = conflicts
        if self.deadline is not None:
            left = int((self.deadline - time.perf_counter()) * 1000)
            if left <= 0:
                self.timed_out = True
                return z3.unknown
            # the parameter is set again only when it is longer than the time left by more
            # than the slack, or shorter (each set costs as much as a small check): a check
            # overruns the deadline by at most the slack, and is never cut off before it
            if not left <= z.timeout <= left + self._slack_ms:
                z.timeout = max(1, left)
                self.solver.set("timeout", z.timeout)
        elif z.timeout != _UNBOUNDED:  # left by an earlier session of a cached solver
            z.timeout = _UNBOUNDED
            self.solver.set("timeout", _UNBOUNDED)
        self.checks += 1
        lits = [*self._guards, *extra]
        array = (z3.Ast * len(lits))(*lits)
        answer = z3.CheckSatResult(
            z3.Z3_solver_check_assumptions(self._ref, self._s, len(lits), array)
        )
        if answer == z3.unknown:
            # a time-out answers "canceled" (or "timeout"): with Z3's SIGINT handling off, a
            # Ctrl-C is Python's KeyboardInterrupt, raised as soon as this check returns
            reason = self.solver.reason_unknown()
            if limited and reason == "max-conflicts-reached":
                self.optimal = False  # cut off: not a time-out, the next checks go on
            else:
                self.timed_out = True
        return answer

    def _guarded(self, term: BoolTerm | str) -> Any:
        """Assert a term (or the text of one) under a fresh guard literal; return the guard.

        A kept solver keeps the guards by text: a later session asking for the same bound
        (over the same names, so the same constraint) assumes the guard already there.
        """
        text = term if isinstance(term, str) else self._text(term)
        z = self._z
        assert z is not None
        name = z.guard_of.get(text)
        if name is None:
            name = f"gd{z.guards}"
            z.guards += 1
            self.solver.from_string(f"(declare-const {name} Bool)(assert (=> {name} {text}))")
            if self._cache is not None:
                z.guard_of[text] = name
        if self._cache is not None:
            z.used.add(name)
        return self._lit(name)

    def _text(self, term: BoolTerm) -> str:
        """The text of a term over the problem's variables (new ones are refused: the solver
        has parsed the problem's declarations already)."""
        known = len(self.problem._vars)
        text = self.problem.term_text(term)
        if len(self.problem._vars) != known:
            new = ", ".join(n for _, n in self.problem._vars[known:])
            raise ValueError(f"a term added to a session uses undeclared variables: {new}")
        return text

    def _cost(self, terms: Sequence[tuple[int, str]]) -> int:
        """The model's cost of ``terms`` (the weights of the broken ones)."""
        m, true = self._model, self._reader.is_true
        return sum(w for w, name in terms if true(m, self._lit(name)))

    def _neg(self, name: str) -> Any:
        lit = self._negs.get(name)
        if lit is None:
            lit = self._negs[name] = z3.Z3_mk_not(self._ref, self._lit(name))
            z3.Z3_inc_ref(self._ref, lit)
        return lit

    def _lit(self, name: str) -> Any:
        self._open()
        return self._reader.const(name)

    def _open(self) -> None:
        if self.solver is None:
            raise RuntimeError("this session is closed (its Z3 context is freed)")

    def _fail(self) -> bool:
        self.optimal = False
        return False

    def minimize_groups(
        self,
        order: Sequence[str] | None = None,
        dense: Iterable[str] = (),
        floors: Mapping[str, tuple[int, bool]] | None = None,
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

        ``floors`` are the :attr:`levels` of an earlier call of this session, when the problem
        has only gained constraints since (lazily found ones): a group whose earlier groups
        reach the same costs as then cannot do better than its cost then, if that was proven,
        so its search stops there without the proof (and a keep at cost 0 known to fail is not
        asked).  The levels reached are left in :attr:`levels`.
        """
        groups = list(order) if order is not None else list(self.problem._soft_groups)
        groups += [g for g in self.problem._soft_groups if g not in groups]
        dense = set(dense)
        groups = [g for g in groups if self.groups.get(g)]
        lexicographic = list(groups)
        levels: dict[str, tuple[int, bool]] = {}
        self.levels = levels

        def floor_of(group: str, fixed: Mapping[str, tuple[int, bool]]) -> int:
            """The cost ``group`` cannot go below, given the levels ``fixed``."""
            if not floors or group not in floors or not floors[group][1]:
                return 0
            for earlier in lexicographic[: lexicographic.index(group)]:
                if earlier not in fixed or fixed[earlier][0] != floors.get(earlier, (-1,))[0]:
                    return 0
            return floors[group][0]

        easy = [g for g in groups if g not in dense]
        unkept: str | None = None  # a group known not to be keepable at cost 0
        for prefix in (easy, easy[:-1]):
            if len(prefix) < 2:
                continue
            at_zero = {g: (0, True) for g in prefix}
            if any(floor_of(g, at_zero) > 0 for g in prefix):
                continue  # known to fail
            keep = [self._neg(n) for g in prefix for _, n in self.groups[g]]
            answer = self._check(keep)
            if answer == z3.unknown:
                return self._fail()
            if answer == z3.sat:
                self._take_model()
                self._guards.extend(keep)
                levels.update(at_zero)
                groups = [g for g in groups if g not in prefix]
                if prefix is not easy:
                    unkept = easy[-1]  # all of easy failed where all but it succeeded
                break
        for group in groups:
            terms = self.groups[group]
            known = floor_of(group, levels)
            if group not in dense and group != unkept and known == 0:
                keep = [self._neg(n) for _, n in terms]
                answer = self._check(keep)
                if answer == z3.unknown:
                    return self._fail()
                if answer == z3.sat:
                    self._take_model()
                    self._guards.extend(keep)
                    levels[group] = (0, True)
                    continue
            if self._model is None:
                if self._check() != z3.sat:
                    return self._fail()
                self._take_model()
            cost = self._cost(terms)
            # below the smallest weight only cost 0 is left, which was just found impossible
            floor = max(known, min(w for w, _ in terms) if group not in dense else 0)
            proven = True
            while cost > 0 and cost - 1 >= floor:
                bound = self._guarded(_pb_text(terms, cost - 1))
                answer = self._check([bound], proof=group in dense)
                if answer == z3.sat:
                    self._take_model()
                    cost = self._cost(terms)
                    continue
                if answer == z3.unknown and self.timed_out:
                    return self._fail()
                proven = answer == z3.unsat
                break
            levels[group] = (cost, proven)
            # hold this level at its optimum while the next ones are optimised
            if cost == 0:
                self._guards.extend(self._neg(n) for _, n in terms)
            else:
                self._guards.append(self._guarded(_pb_text(terms, cost)))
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
        if self._cache is not None:
            # the solver stays for the next session: only this session's model is released
            self._set_model(None)
        else:
            # the raw handles need no release of their own: deleting the context frees them
            _CONTEXTS.dispose(self.solver, self.ctx)
        self._model = self.solver = self.ctx = self._ref = self._s = self._z = None
        self._reader = _Reader.__new__(_Reader)
        self._negs, self._guards, self._decoded = {}, [], None

    def relax(self) -> None:
        """Take back the bounds of :meth:`minimize_groups` and :meth:`improve`."""
        self._guards = list(self._base)

    def improve(
        self,
        bound: BoolTerm,
        lazy: Callable[[SmtResult], Sequence[BoolTerm]] | None = None,
        rounds: int = 50,
    ) -> SmtStatus:
        """Try to satisfy ``bound`` too (a check bounded like a proof); keep it and the new
        model if possible.

        ``lazy`` gives the constraints a new model breaks that the problem left to be added
        when needed: they are added for good and the check made again (at most ``rounds``
        times; then the bound counts as cut off), so a model that breaks one is never kept.

        Returns
        -------
        SmtStatus
            ``SAT``: the bound holds from now on, in a new model; ``UNSAT``: no model meets it;
            ``UNKNOWN``: the check was cut off (the result is then not proven optimal) or the
            time limit has expired.
        """
        if self.timed_out:
            return SmtStatus.UNKNOWN
        guard = self._guarded(bound)
        for _ in range(rounds):
            answer = self._check([guard], proof=True)
            if answer == z3.unknown:
                self.optimal = False
                return SmtStatus.UNKNOWN
            if answer != z3.sat:
                return SmtStatus.UNSAT
            model = _model(self._ref, self._s)
            z3.Z3_model_inc_ref(self._ref, model)
            decoded = self._decode(model) if lazy is not None else None
            terms = lazy(decoded) if lazy is not None and decoded is not None else ()
            if not terms:
                self._set_model(model)
                if decoded is not None:
                    self._decoded = (model, decoded)  # result() need not decode it again
                self._guards.append(guard)
                return SmtStatus.SAT
            z3.Z3_model_dec_ref(self._ref, model)
            for term in terms:
                self.add(term)
        self.optimal = False
        return SmtStatus.UNKNOWN

    def add(self, term: BoolTerm) -> None:
        """Add a hard constraint for good (a lazily found conflict).

        In a cached solver it holds for the rest of this session only (it was found for this
        problem): it is guarded, and its guard joins those assumed in every check.
        """
        self._open()
        if self._cache is None:
            self.solver.from_string(f"(assert {self._text(term)})")
            return
        guard = self._guarded(term)
        self._base.append(guard)
        self._guards.append(guard)

    def result(self, decode: Iterable[Var] | None = None) -> SmtResult:
        """The current model, decoded (once per model when every variable is asked for)."""
        if self._decoded is not None and self._decoded[0] is self._model and decode is None:
            res = self._decoded[1]
            res.optimal = self.optimal and not self.timed_out
            return res
        if self._model is None:
            return SmtResult(status=SmtStatus.UNKNOWN, build_seconds=self.build_seconds)
        res = self._decode(self._model, decode)
        if decode is None:
            self._decoded = (self._model, res)
        return res

    def _decode(self, model: Any, decode: Iterable[Var] | None = None) -> SmtResult:
        """A model (a raw handle of this session's context), decoded."""
        res = SmtResult(status=SmtStatus.SAT, build_seconds=self.build_seconds)
        res.has_model = True
        res.optimal = self.optimal and not self.timed_out
        res.values = self._reader.read(model, self.problem.names(decode))
        return res


def _pb_text(terms: Sequence[tuple[int, str]], bound: int) -> str:
    """The pseudo-Boolean bound on the session's soft-term literals (named here, not
    variables of the problem)."""
    weights = " ".join(str(w) for w, _ in terms)
    names = " ".join(n for _, n in terms)
    return f"((_ pble {bound} {weights}) {names})"
