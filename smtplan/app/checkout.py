"""The smtplan checkout: where the project's trials, domains and committed results live.

The experiments and some benchmarks run the paper's trials (``experiments/trials/*.toml``, on
``domains/*.ddl``), which are part of the repository, not of the installed package.  They look
for a checkout in the current directory first, then around the package itself (an editable
install); elsewhere they say so in one line.
"""

from __future__ import annotations

from pathlib import Path

from smtplan.core.errors import SmtPlanError

__all__ = ["find_checkout", "require_checkout"]

#: what marks a directory as the root of a smtplan checkout
MARKER = Path("experiments") / "trials"


def find_checkout(*candidates: Path) -> Path | None:
    """The first of ``candidates`` (default: the current directory, then the directory above
    the package) that holds ``experiments/trials``; None when none does."""
    places = candidates or (Path.cwd(), Path(__file__).resolve().parents[2])
    for place in places:
        if (place / MARKER).is_dir():
            return place
    return None


def require_checkout(what: str, *candidates: Path) -> Path:
    """The checkout (as :func:`find_checkout`), or an error naming ``what`` needs it.

    Raises
    ------
    SmtPlanError
        One line: run ``what`` from the root of the checkout.
    """
    root = find_checkout(*candidates)
    if root is None:
        raise SmtPlanError(
            f"run {what} from the root of the smtplan checkout (no experiments/trials here)"
        )
    return root
