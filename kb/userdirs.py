"""Where signworld keeps files of its own in the user's home: caches and the shell's history.

The folders follow the XDG base directories: a signworld variable names the folder outright, else
the XDG variable names the directory it goes in, else the XDG default below the home folder. The
grammar cache (:mod:`signlang.cache`) and the shell's history (:mod:`engine.ui.repl`) look here.
The compiled grid kernels' cache (``grid._jit.cache_dir``) follows the same rule with a copy of
its own: ``grid`` imports nothing of ours, ``kb`` included.

Examples
--------
>>> user_dir("data", {"SIGNWORLD_DATA_DIR": "/tmp/sw-data"})
PosixPath('/tmp/sw-data')
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Literal

# per kind: the signworld variable, the XDG variable, the XDG default below the home folder
_KINDS = {
    "cache": ("SIGNWORLD_CACHE_DIR", "XDG_CACHE_HOME", (".cache",)),
    "data": ("SIGNWORLD_DATA_DIR", "XDG_DATA_HOME", (".local", "share")),
}


def user_dir(kind: Literal["cache", "data"], environ: Mapping[str, str] = os.environ) -> Path | None:
    """signworld's folder for the user's ``kind`` of files (not created here), by ``environ``.

    ``$SIGNWORLD_CACHE_DIR`` (for ``"data"``: ``$SIGNWORLD_DATA_DIR``) when set, else
    ``$XDG_CACHE_HOME/signworld`` (``$XDG_DATA_HOME/signworld``), else ``~/.cache/signworld``
    (``~/.local/share/signworld``). An empty variable counts as unset. None when the folder would
    be below a home folder (the process's, :meth:`pathlib.Path.home`) that is unknown or missing:
    a home is never created.

    Examples
    --------
    >>> user_dir("cache", {"XDG_CACHE_HOME": "/tmp/xdg", "SIGNWORLD_CACHE_DIR": ""})
    PosixPath('/tmp/xdg/signworld')
    """
    own, xdg, default = _KINDS[kind]
    explicit = environ.get(own)
    if explicit:
        return Path(explicit)
    base = environ.get(xdg)
    if base:
        return Path(base) / "signworld"
    try:
        home = Path.home()
    except RuntimeError:  # no $HOME and no password entry
        return None
    if not home.is_dir():
        return None
    return home.joinpath(*default, "signworld")


__all__ = ["user_dir"]
