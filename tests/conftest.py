"""Shared fixtures: paths to the reference corpus and the project's domains."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED = ROOT.parent / "shared"
CORPUS = SHARED / "reference" / "metacsp"
DOMAINS = ROOT / "domains"


@pytest.fixture(scope="session")
def corpus_dir() -> Path:
    if not CORPUS.is_dir():
        pytest.skip("the meta-CSP corpus (../shared/reference/metacsp) is not present")
    return CORPUS


@pytest.fixture(scope="session")
def domains_dir() -> Path:
    return DOMAINS
