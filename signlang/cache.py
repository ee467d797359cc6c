"""Where analysed lark grammars are cached between processes (the .sign and the PDDL grammar).

Analysing a grammar (LALR tables) takes a good part of a second; loading the analysis takes a
hundredth of that. The cache is a user cache folder, never the working directory, written on the
first parse of a process that finds none. It is optional: ``SIGNWORLD_NO_CACHE`` set to anything
but an empty string means no cache file is read or written (each process analyses the grammar
itself); a home folder that is missing, read-only or unknown is not an error either, the grammar
is then analysed without a cache.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import lark

from kb.userdirs import user_dir

NO_CACHE_VARIABLE = "SIGNWORLD_NO_CACHE"


def cache_file(grammar: str) -> Path | None:
    """Where the analysed grammar is cached: ``lark/`` in signworld's user cache folder.

    The folder is :func:`kb.userdirs.user_dir` ``("cache")``: ``$SIGNWORLD_CACHE_DIR`` when set,
    else ``$XDG_CACHE_HOME/signworld``, else ``~/.cache/signworld``; the name carries a digest of the grammar and the lark version, so an
    edited grammar never meets a stale table. None (no cache) when ``$SIGNWORLD_NO_CACHE`` is
    set, when the home folder is unknown or missing (it is never created), or when the
    directory cannot be created.

    Examples
    --------
    >>> cache_file("start: NAME").suffix
    '.pickle'
    """
    if os.environ.get(NO_CACHE_VARIABLE):
        return None
    base = user_dir("cache")
    if base is None:
        return None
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
    damaged or unreadable file makes lark rebuild (and try to rewrite) it. A new file is written
    under a private name, then renamed: a concurrent reader never sees half a file; a folder
    that cannot be written leaves no file and no error.

    Examples
    --------
    >>> cached_lark("start: NAME\nNAME: /[a-z]+/", "doctest", parser="lalr").parse("abc").data
    'start'
    """
    target = cache_file(key)
    if target is None:
        return lark.Lark(grammar, **options)
    if target.exists():
        return lark.Lark(grammar, cache=str(target), **options)
    partial = target.with_name(f"{target.name}.{os.getpid()}.tmp")
    parser = lark.Lark(grammar, cache=str(partial), **options)
    if partial.is_file():  # lark writes nothing (and says nothing) where it cannot write
        try:
            os.replace(partial, target)
        except OSError:
            partial.unlink(missing_ok=True)
    return parser


__all__ = ["NO_CACHE_VARIABLE", "cache_file", "cached_lark"]
