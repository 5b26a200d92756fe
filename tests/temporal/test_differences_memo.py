"""The memo of a relation's difference constraints: the same answers as computing them, never
shared between relations, bounded."""

from __future__ import annotations

import re

import pytest

from smtplan.core.relations import BASIC_RELATIONS, RELATIONS, hull
from smtplan.temporal import stn as stn_module
from smtplan.temporal.stn import symbolic_differences

BOUNDS: list[tuple[tuple[int | None, int | None], ...]] = [(), ((1, 5),), ((0, None),)]


@pytest.mark.parametrize("name", sorted(RELATIONS))
def test_memoised_differences_are_the_computed_ones(name: str) -> None:
    spec = RELATIONS[name]
    for bounds in BOUNDS:
        for horizon in (None, 1000):
            try:
                computed = stn_module._differences(spec, bounds, horizon)
            except ValueError as exc:
                with pytest.raises(ValueError, match=re.escape(str(exc))):
                    symbolic_differences(spec, bounds, horizon)
                continue
            first = symbolic_differences(spec, bounds, horizon)
            first.append(("AS", "AE", 0, 0))  # a caller's list: the memo keeps its own
            assert symbolic_differences(spec, bounds, horizon) == computed


def test_bounds_written_as_lists_are_computed() -> None:
    spec = RELATIONS["During"]
    groups = [[1, 5], [2, 6]]
    got = symbolic_differences(spec, groups, None)  # type: ignore[arg-type]
    assert got == stn_module._differences(spec, [(1, 5), (2, 6)], None)


def test_two_hulls_never_share_an_entry() -> None:
    a = hull(["Before", "Meets"])
    b = hull(["After", "MetBy"])
    assert symbolic_differences(a, (), None) != symbolic_differences(b, (), None)
    assert symbolic_differences(a, (), None) == stn_module._differences(a, (), None)


def test_the_memo_stays_bounded(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(stn_module, "_DIFFS", {})
    monkeypatch.setattr(stn_module, "_DIFFS_MAX", 8)
    spec = RELATIONS["Release"]
    for t in range(50):
        assert symbolic_differences(spec, ((t, t),), 100) == [("O", "AS", t, t)]
        assert len(stn_module._DIFFS) <= 8
    assert symbolic_differences(RELATIONS[BASIC_RELATIONS[0]], (), None)
