"""Save a figure as PNG, PDF and SVG under one stem, with its caption in a file beside it.

Every figure smtplan writes goes through :func:`save_figure`, so every figure exists as a
raster (PNG, 150 dpi) and as two vector formats (PDF with embedded TrueType fonts, as
publishers ask, and SVG), and the same drawing gives the same bytes: the files carry no
creation date and SVG element ids are salted with a fixed string.  A figure's caption is not
drawn into the image; it is written as Markdown to ``<stem>.md`` (:func:`write_caption`), from
where the README and a paper take it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["DPI", "FORMATS", "caption_path", "read_caption", "save_figure", "write_caption"]

#: the formats every figure is written in, the first one being the path returned
FORMATS: tuple[str, ...] = ("png", "pdf", "svg")
#: the raster resolution
DPI = 150

#: per format: metadata that would change from run to run, removed
_METADATA: dict[str, dict[str, Any]] = {
    "png": {"Software": None},
    "pdf": {"CreationDate": None, "Producer": None, "Creator": None},
    "svg": {"Date": None, "Creator": None},
}
#: settings that make vector files portable and reproducible
_RC: dict[str, Any] = {"pdf.fonttype": 42, "svg.hashsalt": "smtplan", "svg.fonttype": "path"}


def save_figure(
    fig: Any,
    path: str | Path,
    *,
    caption: str | None = None,
    formats: Sequence[str] = FORMATS,
    dpi: int = DPI,
) -> Path:
    """Write ``fig`` as ``<stem>.<format>`` for each format, and its caption if given.

    Parameters
    ----------
    fig:
        A matplotlib figure.
    path:
        The figure's path; only its folder and stem count (``fig3.png`` and ``fig3`` write
        the same files).
    caption:
        Markdown text written to ``<stem>.md`` (see :func:`write_caption`).
    formats:
        File formats, by extension.
    dpi:
        Resolution of raster formats.

    Returns
    -------
    Path
        The file of the first format.
    """
    import matplotlib

    base = Path(path)
    stem = base.with_suffix("") if base.suffix.lstrip(".") in formats else base
    stem.parent.mkdir(parents=True, exist_ok=True)
    written = []
    with matplotlib.rc_context(_RC):  # type: ignore[arg-type]
        for fmt in formats:
            out = stem.with_name(f"{stem.name}.{fmt}")
            fig.savefig(out, format=fmt, dpi=dpi, metadata=_METADATA.get(fmt))
            written.append(out)
    if caption is not None:
        write_caption(written[0], caption)
    return written[0]


def caption_path(figure: str | Path) -> Path:
    """Return the caption file of a figure (``fig3.png`` -> ``fig3.md``)."""
    return Path(figure).with_suffix(".md")


def write_caption(figure: str | Path, caption: str) -> Path:
    """Write a figure's caption (Markdown, one paragraph per line) beside it."""
    out = caption_path(figure)
    out.write_text(caption.strip() + "\n", encoding="utf-8")
    return out


def read_caption(figure: str | Path) -> str | None:
    """Return the caption written beside a figure, or None if it has none."""
    path = caption_path(figure)
    return path.read_text(encoding="utf-8").strip() if path.is_file() else None
