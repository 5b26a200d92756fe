"""Random mutations of real files never make the readers fail with anything but their own errors.

Each example takes a corpus or hospital file, cuts it into pieces (blanks, punctuation, words)
and deletes, duplicates, swaps or inserts pieces and parentheses.  Reading the result must either
succeed or raise a :class:`~smtplan.core.errors.SmtPlanError` subclass: an ``IndexError``,
``KeyError``, ``RecursionError``, ``ValueError`` ... escaping is a bug.  When the mutated domain
still reads, formatting it must read back into an equal model.
"""

from __future__ import annotations

import contextlib
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smtplan.core.errors import SmtPlanError
from smtplan.ddl import format_domain, parse_domain, parse_trace
from tests.ddl.cases import CORPUS, CORPUS_DOMAINS, CORPUS_TRACES, DOMAINS, HOSPITAL_DOMAINS

_PIECE = re.compile(r"\s+|[()\[\],]|[^\s()\[\],]+")


def _texts(paths: list[Path]) -> list[tuple[str, list[str]]]:
    """Return (name, pieces) of each file that exists."""
    return [(p.name, _PIECE.findall(p.read_text())) for p in paths if p.is_file()]


DOMAIN_TEXTS = _texts(
    [CORPUS / "domains" / c.file for c in CORPUS_DOMAINS]
    + [DOMAINS / c.file for c in HOSPITAL_DOMAINS]
)
TRACE_TEXTS = _texts([CORPUS / "sensorTraces" / t.file for t in CORPUS_TRACES])

# Derandomized, and without an example database, so every run checks the same examples and
# leaves no files behind; deadline=None because the large corpus files take a few ms each.
_SETTINGS: dict = {
    "deadline": None,
    "derandomize": True,
    "database": None,
    "suppress_health_check": [HealthCheck.too_slow],
}

# A mutation: (kind, position, other position); positions are taken modulo the piece count.
_MUTATION = st.tuples(
    st.sampled_from(["delete", "duplicate", "swap", "open", "close", "drop-paren"]),
    st.integers(min_value=0, max_value=10**6),
    st.integers(min_value=0, max_value=10**6),
)


def _mutate(pieces: list[str], mutations: list[tuple[str, int, int]]) -> str:
    """Apply the mutations to a copy of the pieces and join them."""
    out = list(pieces)
    for kind, i, j in mutations:
        if not out:
            break
        i, j = i % len(out), j % len(out)
        if kind == "delete":
            del out[i]
        elif kind == "duplicate":
            out.insert(i, out[i])
        elif kind == "swap":
            out[i], out[j] = out[j], out[i]
        elif kind in ("open", "close"):
            out.insert(i, "(" if kind == "open" else ")")
        else:
            parens = [k for k, piece in enumerate(out) if piece in "()" and piece]
            if parens:
                del out[parens[i % len(parens)]]
    return "".join(out)


@pytest.mark.slow
@pytest.mark.skipif(not DOMAIN_TEXTS, reason="no domain files present")
@settings(max_examples=300, **_SETTINGS)
@given(
    index=st.integers(min_value=0, max_value=len(DOMAIN_TEXTS) - 1 if DOMAIN_TEXTS else 0),
    mutations=st.lists(_MUTATION, min_size=1, max_size=6),
)
def test_mutated_domains_raise_only_smtplan_errors(index: int, mutations: list) -> None:
    name, pieces = DOMAIN_TEXTS[index]
    text = _mutate(pieces, mutations)
    try:
        domain = parse_domain(text, name)
    except SmtPlanError as exc:
        assert exc.pos is not None
        assert "\n" not in str(exc)
        return
    assert parse_domain(format_domain(domain), "formatted.ddl") == domain


@pytest.mark.skipif(not TRACE_TEXTS, reason="no trace files present")
@settings(max_examples=100, **_SETTINGS)
@given(
    index=st.integers(min_value=0, max_value=len(TRACE_TEXTS) - 1 if TRACE_TEXTS else 0),
    mutations=st.lists(_MUTATION, min_size=1, max_size=4),
)
def test_mutated_traces_raise_only_smtplan_errors(index: int, mutations: list) -> None:
    name, pieces = TRACE_TEXTS[index]
    try:
        trace = parse_trace(_mutate(pieces, mutations), name)
    except SmtPlanError as exc:
        assert exc.pos is not None
        return
    assert list(trace.times) == sorted(set(trace.times))


@settings(max_examples=100, **_SETTINGS)
@given(st.text(alphabet="()[],:# \n\tab1-IN?F", max_size=200))
def test_random_text_raises_only_smtplan_errors(text: str) -> None:
    for read in (parse_domain, parse_trace):
        with contextlib.suppress(SmtPlanError):
            read(text, "random")
