"""Where analysed lark grammars are cached between processes (the .sign and the PDDL grammar).

Analysing a grammar (LALR tables) takes a good part of a second; loading the analysis takes a
hundredth of that. The cache is a user cache folder, never the working directory.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import lark


def cache_file(grammar: str) -> Path | None:
    """Where the analysed grammar is cached: ``signworld/lark/`` in the user cache directory.

    ``$SIGNWORLD_CACHE_DIR`` when set, else ``$XDG_CACHE_HOME/signworld``, else
    ``~/.cache/signworld``; the name carries a digest of the grammar and the lark version, so an
    edited grammar never meets a stale table. None when the directory cannot be created.

    Examples
    --------
    >>> cache_file("start: NAME").suffix
    '.pickle'
    """
    explicit = os.environ.get("SIGNWORLD_CACHE_DIR")
    if explicit:
        base = Path(explicit)
    else:
        xdg = os.environ.get("XDG_CACHE_HOME")
        base = (Path(xdg) if xdg else Path.home() / ".cache") / "signworld"
    digest = hashlib.sha1(f"{grammar}\0{lark.__version__}\0{sys.version_info[:2]}".encode()).hexdigest()
    folder = base / "lark"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return folder / f"signlang-{digest[:16]}.pickle"


def cached_lark(grammar: str, key: str, **options: object) -> lark.Lark:
    """``Lark(grammar, **options)``, its analysis loaded from :func:`cache_file` (``key``) when it
    is there, else made and stored for the next process.

    The analysis (LALR tables, strict collision check) takes ~0.2 s; loading it ~0.01 s. A
    damaged file makes lark rebuild (and rewrite) it. A new file is written under a private name,
    then renamed: a concurrent reader never sees half a file.
    """
    target = cache_file(key)
    if target is None:
        return lark.Lark(grammar, **options)
    if target.exists():
        return lark.Lark(grammar, cache=str(target), **options)
    partial = target.with_name(f"{target.name}.{os.getpid()}.tmp")
    parser = lark.Lark(grammar, cache=str(partial), **options)
    try:
        os.replace(partial, target)
    except OSError:
        partial.unlink(missing_ok=True)
    return parser


__all__ = ["cache_file", "cached_lark"]
