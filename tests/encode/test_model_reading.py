"""Reading models: Booleans packed into one term read as one by one, uncompacted models."""

from __future__ import annotations

import pytest
import z3
from hypothesis import given, settings
from hypothesis import strategies as st

from smtplan.encode import smt
from smtplan.encode.terms import BoolVar, IntVar, ge, le, not_


def _session(ints: list[int | None], bools: list[bool | None]) -> tuple[smt.Session, list]:
    """A sat session over the values given (None: the variable is left free)."""
    p = smt.SmtProblem()
    xs = [IntVar("x", (i,)) for i in range(len(ints))]
    bs = [BoolVar("b", (i,)) for i in range(len(bools))]
    # interleaved, so that the order of a decode matters
    order = [v for pair in zip(xs, bs, strict=False) for v in pair]
    order += xs[len(bs) :] + bs[len(xs) :]
    p.declare(*order)
    for x, v in zip(xs, ints, strict=True):
        if v is not None:
            p.add(ge(x, v))
            p.add(le(x, v))
    for b, v in zip(bs, bools, strict=True):
        if v is not None:
            p.add(b if v else not_(b))
    s = p.session()
    assert s._check() == z3.sat
    s._take_model()
    return s, order


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.one_of(st.none(), st.integers(-(2**70), 2**70)), max_size=12),
    st.lists(st.one_of(st.none(), st.booleans()), min_size=0, max_size=60),
)
def test_packed_reads_equal_reads_one_by_one(ints: list[int | None], bools: list) -> None:
    s, order = _session(ints, bools)
    try:
        names = s.problem.names(None)
        each = s._reader._read_each(s._model, names)
        reads = [s._reader.read(s._model, names) for _ in range(3)]
        for r in reads:
            assert r == each
            assert list(r) == order  # in the order asked for
        packed = len(bools) >= smt.PACK_MIN
        assert (s._reader._pack is not None) == packed
        # a value outside int64 reads 0, a free variable 0 or False, as before
        for x, v in zip(order, [each[x] for x in order], strict=True):
            if isinstance(x, IntVar):
                given_value = ints[x.ids[0]]
                fits = given_value is not None and -(2**63) <= given_value < 2**63
                assert v == (given_value if fits else 0)
            else:
                assert v is (bools[x.ids[0]] is True)
    finally:
        s.close()


def test_a_pack_follows_the_variables_asked_for() -> None:
    s, order = _session([1, 2], [True, False] * 10)
    try:
        reader, model = s._reader, s._model
        all_names = s.problem.names(None)
        some = s.problem.names([v for v in order if isinstance(v, BoolVar)][:18])
        for names in (all_names, all_names, some, some, all_names):
            assert reader.read(model, names) == reader._read_each(model, names)
        # the last pack made stays (one read of other variables does not replace it)
        assert reader._pack is not None and len(reader._pack.bools) == 18
    finally:
        s.close()


def test_models_are_taken_uncompacted_and_the_parameter_put_back() -> None:
    solver = z3.SimpleSolver()
    assert solver.check() == z3.sat
    for before in ("false", "true"):
        z3.set_param("model.compact", before)
        model = smt._model(solver.ctx.ref(), solver.solver)
        assert model
        assert z3.get_param("model.compact") == before


def test_models_are_read_through_the_bare_c_functions() -> None:
    # the wrappers check Z3's error code after every call: a second foreign call each
    for name in ("model_eval", "get_bool_value", "get_numeral_int64", "mk_const", "inc_ref"):
        assert getattr(smt._C, name) is not getattr(z3, f"Z3_{name}")


def test_an_error_of_a_bare_call_is_raised_by_the_check() -> None:
    ctx = z3.Context()
    ref = ctx.ref()
    smt._C.check(ref)  # nothing to raise
    boolean = z3.Bool("b", ctx).as_ast()
    assert smt._C.mk_string_symbol(ref, b"b")
    numeral_string = smt._bare(z3.Z3_get_numeral_string)
    numeral_string(ref, boolean)  # not a numeral: Z3 sets its error code, nothing raises
    with pytest.raises(z3.Z3Exception, match="invalid argument"):
        smt._C.check(ref)
