"""Tab completion of the interactive shell (:mod:`engine.ui.repl`): command names, then sign names,
agent names, step ids or files after the command.

A module of its own so that only an interactive shell imports prompt_toolkit.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from prompt_toolkit.completion import CompleteEvent, Completer, Completion
from prompt_toolkit.document import Document

from engine.ui.repl import CommandError

if TYPE_CHECKING:
    from engine.ui.repl import Repl


class ShellCompleter(Completer):
    """Completes command names, then sign / agent names / step ids after the command."""

    def __init__(self, repl: Repl) -> None:
        self.repl = repl

    def _words(self, kind: str) -> list[str]:
        repl = self.repl
        if kind == "command":
            return list(repl.commands)
        if kind == "agent":
            return list(repl.world.agent_names) if repl.world is not None else []
        if kind == "sign":
            return repl.sign_names()
        if kind == "step":
            try:
                result = repl.coalition_result()
            except CommandError:  # nothing to explain yet
                return []
            from engine.ui.explain import valid_ids

            return valid_ids(result)
        return []

    def _files(self, fragment: str, suffixes: tuple[str, ...]) -> Iterator[Completion]:
        """Folders and files (with one of ``suffixes``) whose path starts with ``fragment``."""
        folder, _, prefix = fragment.rpartition("/")
        base = Path(os.path.expanduser(folder + "/")) if "/" in fragment else Path(".")
        try:
            entries = sorted(os.scandir(base), key=lambda e: e.name)
        except OSError:
            return
        for entry in entries:
            if not entry.name.startswith(prefix) or (entry.name.startswith(".") and not prefix.startswith(".")):
                continue
            try:
                is_dir = entry.is_dir()
            except OSError:
                continue
            if not is_dir and suffixes and not entry.name.lower().endswith(suffixes):
                continue
            shown = entry.name + ("/" if is_dir else "")
            yield Completion(shown, start_position=-len(prefix), display=shown)

    def get_completions(self, document: Document, complete_event: CompleteEvent) -> Iterator[Completion]:
        text = document.text_before_cursor.lstrip()
        if " " not in text:
            for name in self.repl.commands:
                if name.startswith(text.lower()):
                    yield Completion(name, start_position=-len(text))
            return
        name, _, rest = text.partition(" ")
        command = self.repl.commands.get(name.lower())
        if command is None or not command.completes:
            return
        kinds = command.completes.split()
        if kinds == ["file"]:  # the last word: load takes several files, picture one
            suffixes = (".sign",) if command.name == "load" else (".png", ".svg")
            yield from self._files(rest.rsplit(" ", 1)[-1], suffixes)
            return
        if len(kinds) > 1:  # "agent sign": the first word is an agent, the rest a sign name
            first, space, tail = rest.partition(" ")
            if not space:
                kind, fragment = kinds[0], first
            else:
                kind, fragment = kinds[1], tail
        elif kinds[0] in ("sign",) and command.name == "recognize":
            kind, fragment = "sign", rest.rsplit(" ", 1)[-1]
        else:
            kind, fragment = kinds[0], rest
        bare = fragment.lstrip('"').lower()
        for word in self._words(kind):
            if word.lower().startswith(bare):
                yield Completion(word, start_position=-len(fragment))


__all__ = ["ShellCompleter"]
