"""The fast path of the ``.sign`` parser: one regular-expression scanner fused with an LALR loop
that runs lark's own tables and callbacks (several times faster than stock lark on large files;
the loop's steps are compiled per stack configuration, see :class:`FastParser`).

:mod:`signlang.parser` builds the lark parser and the transformer; this module is the only one
that reads lark's internals, which are not part of lark's public API and may change in any
release. It needs ``lark>=1.3`` (``lark.TextSlice``, the ``Lexer`` interface version 2); the pin
is in ``pyproject.toml``, and the suite checks this path against stock lark
(``tests/signlang/test_fast_parser.py``), trees and positions, on mangled inputs.
``SIGNWORLD_PARSER=lark`` (or ``parse(..., fast=False)``) bypasses this module entirely.

Lark internals read here, and what for:

- ``lark.lexer.Lexer`` with ``__future_interface__ = 2``: the base of :class:`SignLexer`, called
  as ``lex(lexer_state, parser_state)``;
- ``LexerConf.terminals`` (``TerminalDef.name``, ``.pattern.type``, ``.pattern.value``,
  ``.pattern.to_regexp()``), ``LexerConf.ignore`` and ``LexerConf.terminals_by_name``: the
  terminals the scanner is compiled from;
- ``LexerState.text`` (a ``TextSlice``) and ``ParserState.parse_conf.parse_table.states`` /
  ``ParserState.state_stack``: the text, and the current state whose terminals decide whether
  a word is a keyword;
- ``Lark.parser`` (the parsing frontend): ``.lexer`` (the :class:`SignLexer` lark made) and
  ``.parser.parser`` (``LALR_Parser`` -> ``_Parser``) with ``.parse_table`` (``.states``,
  ``.start_states``, ``.end_states``) and ``.callbacks`` (rule -> callback);
- ``lark.parsers.lalr_analysis.Shift``: tells shifts from reductions in the table;
- ``Rule.expansion`` (symbols' ``.name`` and ``.is_term``), ``Rule.origin.name``,
  ``Rule.alias``, ``Rule.options.template_source``: the rules behind the reductions;
- ``lark.parse_tree_builder.ChildFilter`` (``.to_include``, ``.append_none``,
  ``.node_builder``) and ``ExpandSingleChild`` (``.node_builder``): how lark shapes a rule's
  children before it calls the transformer, redone here without the wrappers.

Examples
--------
>>> from signlang.parser import parse
>>> parse("sign a", fast=True) == parse("sign a", fast=False)
True
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from lark import Lark, TextSlice, Token
from lark.exceptions import UnexpectedCharacters

# The lark internals this module reads (the attributes it reads are listed in the docstring).
from lark.lexer import Lexer
from lark.parse_tree_builder import ChildFilter, ExpandSingleChild
from lark.parsers.lalr_analysis import Shift as _SHIFT

NO_TOKEN = "_NO_TOKEN"
_CHILD = re.compile(r"\bc\[(\d+)\]")  # a child in the shape of a reduction (see _children)


class SignLexer(Lexer):
    """A contextual lexer in one compiled regular expression, built from the grammar's terminals.

    Lark's contextual lexer tries one pattern set per parser state; here a single alternation
    scans everything and a word that spells a keyword becomes that keyword only when the parser's
    current state accepts it (so ``agent`` is a keyword in ``agent A1 {`` and a sign name in
    ``sign agent``), which is what the contextual lexer does, several times faster.
    """

    __future_interface__ = 2

    def __init__(self, lexer_conf: Any) -> None:
        words = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
        self.keywords: dict[str, str] = {}
        literals: list[tuple[str, str]] = []
        patterns: list[tuple[str, str]] = []
        for terminal in lexer_conf.terminals:
            if terminal.name in lexer_conf.ignore:
                continue
            if terminal.pattern.type == "str":
                if words.match(terminal.pattern.value):
                    self.keywords[terminal.pattern.value] = terminal.name
                else:
                    literals.append((terminal.name, re.escape(terminal.pattern.value)))
            else:
                patterns.append((terminal.name, terminal.pattern.to_regexp()))
        self.patterns = dict(patterns)  # the regular expression of each terminal that has one
        ignored = [t.pattern.to_regexp() for t in lexer_conf.terminals if t.name in lexer_conf.ignore]
        literals.sort(key=lambda item: -len(item[1]))  # "=>" before "="
        # Atomic: a comment must not give back characters for a token to match inside it.
        skip = f"(?>(?:{'|'.join(ignored)})*)"
        alternatives = "|".join(f"(?P<{name}>{pattern})" for name, pattern in patterns + literals)
        # White space and comments are folded into the token that follows them: one match per
        # token. Only the trailing ones match ``rest``.
        self.scanner = re.compile(f"{skip}(?:{alternatives})")
        self.rest = re.compile(skip)
        # For the fast parser: one match at every position, so that a scan never skips a
        # character; where no token matches, the next character alone is NO_TOKEN (trailing
        # white space and comments, or a syntax error).
        assert NO_TOKEN not in lexer_conf.terminals_by_name
        self.stream = re.compile(f"{skip}(?:{alternatives})|(?P<{NO_TOKEN}>[\\s\\S])")

    def lex(self, lexer_state: Any, parser_state: Any) -> Iterator[Token]:
        source = lexer_state.text
        text = source.text if isinstance(source, TextSlice) else source
        start = source.start if isinstance(source, TextSlice) else 0
        end = source.end if isinstance(source, TextSlice) else len(text)
        match = self.scanner.match
        keywords = self.keywords
        states = parser_state.parse_conf.parse_table.states
        stack = parser_state.state_stack
        line = text.count("\n", 0, start) + 1
        line_start = text.rfind("\n", 0, start) + 1
        pos = start
        while pos < end:
            found = match(text, pos, end)
            if found is None:
                # rest matches white space and comments, possibly none: never None
                skipped = self.rest.match(text, pos, end).end()  # type: ignore[union-attr]
                line += text.count("\n", pos, skipped)
                line_start = text.rfind("\n", 0, skipped) + 1
                if skipped == end:
                    return
                accepted = {t for t in states[stack[-1]] if t.isupper()}
                raise UnexpectedCharacters(  # type: ignore[no-untyped-call]
                    text, skipped, line, skipped - line_start + 1, allowed=accepted, state=parser_state
                )
            # every alternative of the pattern is a named group: lastgroup is never None
            kind: str = found.lastgroup  # type: ignore[assignment]
            pos, stop = found.span(kind)
            if pos > found.start():
                newlines = text.count("\n", found.start(), pos)
                if newlines:
                    line += newlines
                    line_start = text.rfind("\n", 0, pos) + 1
            value = found.group(kind)
            if kind == "NAME":
                keyword = keywords.get(value)
                if keyword is not None and keyword in states[stack[-1]]:
                    kind = keyword
            column = pos - line_start + 1
            yield Token(kind, value, pos, line, column, line, column + stop - pos, stop)
            pos = stop


class _Token(str):
    """A token for the fast path: the text plus what the transformer reads (type and position)."""

    __slots__ = ("column", "end_line", "line", "type")


def _children(include: list[tuple[int, bool, int]], append_none: int, expand1: bool, builder: Any) -> Any:
    """A reduction that shapes its children as lark's child filter does, then builds the node.

    ``include``: (index among the popped values, inline it (a ``_rule``'s list), placeholders
    to insert before it); ``append_none`` placeholders go at the end; ``expand1``: a ``?rule``
    with a single child is that child; ``builder`` None: the children list is the value (an
    inlined ``_rule``). The shape is fixed per rule, so it is written out as one list display:
    ``[None, *c[0], c[1]]``.
    """
    parts: list[str] = []
    for index, inline, nones in include:
        parts += ["None"] * nones
        parts.append(f"*c[{index}]" if inline else f"c[{index}]")
    parts += ["None"] * append_none
    if builder is None:
        result = "f"
    elif expand1:
        result = "f[0] if len(f) == 1 else builder(f)"
    else:
        result = "builder(f)"
    namespace: dict[str, Any] = {"builder": builder}
    exec(f"def reduce(c):\n    f = [{', '.join(parts)}]\n    return {result}\n", namespace)
    reduce = namespace["reduce"]
    reduce.shape = (", ".join(parts), result, builder)  # for FastParser._compile to inline it
    return reduce


_APPEND = object()  # reduction marker: `_rule: _rule item` appends the item to the list in place


class _Leaf(tuple[Any, ...]):
    """Shift action of a token whose state only reduces it to a leaf node (``name: NAME``):
    ``(builder, state after the reductions, actions of the state the token was shifted to,
    callbacks of the single-child reductions that follow)``."""


Leaves = Mapping[tuple[str, str], Callable[[str, int, int, int], Any]]


def _tables(
    lark: Lark, leaves: Leaves, transformer_class: type
) -> tuple[dict[str, Any], dict[str, Any], frozenset[str], tuple[dict[str, Any], ...]]:
    """Lark's LALR tables and rule callbacks, laid out for :meth:`FastParser.parse`.

    Per state, a dict from a terminal or rule name to the next state's dict (shift, goto), to a
    reduction ``(callback, symbols popped, values popped, rule name)``, or to a :class:`_Leaf`;
    the dicts of the start and the end state come first.
    Tokens that every rule filters out (anonymous punctuation such as ``(`` and ``,``) get no
    value on the value stack, so they are never built; each reduction shapes its children
    exactly as lark's child filter (placeholders for ``[optional]`` parts, ``_rule`` lists
    inlined) and calls the same transformer method. A token shifted into a state whose only
    action is one reduction of that token alone (a *default reduction*: ``name: NAME``) is
    reduced at once, and so are the single-child reductions that follow in the same way
    (``?feature: name``); a goto into a state that only passes its single child on
    (``?statement: sign_def``) goes on to that rule's goto. A valid input takes these
    reductions whatever comes next, and an invalid one is still rejected at the next token.
    Then the set of terminals that get a value, and every state's dict.

    ``leaves``: ``(rule, terminal) -> builder(text, line, column, end_line)``, the node a rule of
    one token makes (its transformer method ``rule`` of ``transformer_class`` must build the
    same); ``lark``'s own transformer must be an instance of ``transformer_class``.
    """
    parser = lark.parser.parser.parser  # frontend -> LALR_Parser -> _Parser
    table = parser.parse_table
    transformer = lark.options.transformer
    shaped: dict[Any, tuple[list[tuple[int, bool, int]], int, bool, Any]] = {}
    pushed: set[str] = set()
    for rule, callback in parser.callbacks.items():
        include = [(i, False, 0) for i in range(len(rule.expansion))]
        append_none = 0
        if isinstance(callback, ChildFilter):
            include = [(i, inline, nones[0] if nones else 0) for i, inline, *nones in callback.to_include]
            append_none = getattr(callback, "append_none", 0)
            callback = callback.node_builder
        expand1 = isinstance(callback, ExpandSingleChild)
        if expand1:
            callback = callback.node_builder
        name = rule.origin.name
        if name.startswith("_") and not hasattr(transformer, name):
            callback = None  # an inlined rule: its value is the list of its children
        shaped[rule] = (include, append_none, expand1, callback)
        pushed.update(rule.expansion[i].name for i, _, _ in include if rule.expansion[i].is_term)
    reductions = {}
    for rule, (include, append_none, expand1, builder) in shaped.items():
        # Where each symbol's value is on the value stack (terminals without a value have none).
        slots = [i for i, s in enumerate(rule.expansion) if not s.is_term or s.name in pushed]
        where = {i: j for j, i in enumerate(slots)}
        include = [(where[i], inline, nones) for i, inline, nones in include]
        count = len(slots)
        plain = include == [(j, False, 0) for j in range(count)] and not append_none
        if plain and expand1 and count == 1:
            callback = None  # `?rule: one_symbol`: the value stays as it is
        elif plain and builder is not None:
            callback = builder  # the popped values are the children
        elif builder is None and include == [(0, True, 0), (1, False, 0)] and not append_none:
            callback = _APPEND
        elif plain and builder is None:
            callback = list
        else:
            callback = _children(include, append_none, expand1, builder)
        reductions[rule] = (callback, len(rule.expansion), count, str(rule.origin.name))
    raw = table.states

    def default_reduction(state: Any) -> Any:
        """The rule of a one-symbol default reduction in ``state``, else None."""
        actions = {arg for action, arg in raw[state].values() if action is not _SHIFT}
        if len(actions) != 1 or len(actions) != len({id(a) for _, a in raw[state].values()}):
            return None
        (rule,) = actions
        return rule if len(rule.expansion) == 1 else None

    # The state stack holds each state's action dict itself: shifts and gotos name the dict of
    # the next state, so the loop never looks a state number up.
    states: dict[Any, dict[str, Any]] = {state: {} for state in raw}
    for state, actions in raw.items():
        states[state].update(
            {
                str(symbol): states[arg] if action is _SHIFT else reductions[arg]
                for symbol, (action, arg) in actions.items()
            }
        )
    for state, actions in raw.items():
        for symbol, (action, target) in actions.items():
            if action is not _SHIFT or not symbol.isupper() or str(symbol) not in pushed:
                continue
            rule = default_reduction(target)
            if rule is None or not rule.expansion[0].is_term or reductions[rule][2] != 1:
                continue
            method = rule.alias or rule.options.template_source or rule.origin.name
            leaf = leaves.get((method, rule.expansion[0].name))
            builder = getattr(shaped[rule][3], "__func__", None)
            if leaf is None or builder is None or builder is not getattr(transformer_class, method, None):
                continue  # only the transformer's own leaf methods are known to equal the leaves
            goto = actions[rule.origin.name][1]
            then = []
            while (follow := default_reduction(goto)) is not None and not follow.expansion[0].is_term:
                callback = reductions[follow][0]
                if callback is _APPEND or reductions[follow][2] != 1:
                    break
                if callback is not None:
                    then.append(callback)
                goto = actions[follow.origin.name][1]
            states[state][str(symbol)] = _Leaf((leaf, states[goto], states[target], tuple(then)))
    # A goto into a state whose only action is `?rule: one_symbol` (the value stays) goes on
    # to that rule's goto at once: the same steps, without a turn of the loop of their own.
    for state, actions in raw.items():
        for symbol, (action, target) in actions.items():
            if action is not _SHIFT or symbol.isupper():
                continue  # gotos are the shifts of rule names
            final = target
            while (
                (rule := default_reduction(final)) is not None
                and not rule.expansion[0].is_term
                and reductions[rule][0] is None
            ):
                final = actions[rule.origin.name][1]
            states[state][str(symbol)] = states[final]
    start, end = table.start_states["start"], table.end_states["start"]
    return states[start], states[end], frozenset(pushed), tuple(states.values())


class _Config:
    """A configuration of the LALR stack: the action dicts of its states (bottom first) and of
    the state the last token was shifted to (where keywords are recognised), with the steps
    compiled from it so far (terminal -> (step function, next configuration)).

    The grammar's only recursion is its left-recursive lists, so the stack is bounded and the
    configurations are few (a few hundred): each step is compiled once per process.
    """

    __slots__ = ("after_sign", "lexed", "stack", "steps", "sign_read")

    def __init__(self, stack: tuple[dict[str, Any], ...], lexed: dict[str, Any], after_sign: bool) -> None:
        self.stack = stack
        self.lexed = lexed
        # the last token is a `sign` keyword: the declaration may be read whole (FastParser.signs)
        self.after_sign = after_sign
        self.sign_read: _Config | None = None  # the configuration after such a declaration
        # terminal -> (step function or None, next configuration, its steps, its lexed)
        self.steps: dict[str, tuple[Callable[..., None] | None, _Config, dict[str, Any], dict[str, Any]]] = {}


class FastParser:
    """The fused scanner + LALR loop over the tables of ``lark`` (built with ``lexer=SignLexer``).

    Same tokens (:class:`SignLexer`), same tables and callbacks as the lark parser, without the
    per-token generator, token class and parser-state overhead. Punctuation that no rule keeps
    is never made into a token, leaves (names, numbers, variables) are built straight from the
    text (``leaves``, see :func:`_tables`), and positions are counted only for the tokens that
    are kept.

    The LALR loop itself runs once per configuration and terminal (:meth:`_compile`): what a
    token does from a configuration (the reductions it triggers, then its shift) is always the
    same, so it is written out as one straight-line function of the value stack, and a parse
    is one call of such a step per token.
    """

    def __init__(
        self,
        lark: Lark,
        leaves: Leaves,
        transformer_class: type,
        sign_lines: Callable[[Mapping[str, str], frozenset[str]], Any] | None = None,
    ) -> None:
        lexer = lark.parser.lexer
        if not isinstance(lexer, SignLexer):
            raise TypeError(f"FastParser needs a Lark built with lexer=SignLexer, not {type(lexer).__name__}")
        self.lexer = lexer
        self.tables = _tables(lark, leaves, transformer_class)
        # The states a `sign` keyword is shifted to (one in an LALR table: top level and agent
        # blocks share it), and the reader of whole declarations after it (see parse).
        self.sign_states = {id(action) for actions in self.tables[3] if isinstance(action := actions.get("SIGN"), dict)}
        # (Any: only configurations after `sign` call it, and they exist only when it does)
        self.signs: Any = sign_lines(lexer.patterns, self._name_keywords()) if sign_lines is not None else None
        self.configs: dict[tuple[int, ...], _Config] = {}
        self.start = self._config((self.tables[0],), self.tables[0])

    def _name_keywords(self) -> frozenset[str]:
        """The keywords of some state where a name can stand too (``point``, where a feature
        stands): any other word is a name wherever a name can stand."""
        words = {terminal: word for word, terminal in self.lexer.keywords.items()}
        return frozenset(words[t] for actions in self.tables[3] if "NAME" in actions for t in actions if t in words)

    def _config(self, stack: tuple[dict[str, Any], ...], lexed: dict[str, Any]) -> _Config:
        key = (*map(id, stack), id(lexed))
        config = self.configs.get(key)
        if config is None:
            after_sign = self.signs is not None and id(stack[-1]) in self.sign_states
            config = self.configs[key] = _Config(stack, lexed, after_sign)
        return config

    def _sign_read(self, config: _Config) -> _Config:
        """The configuration after a whole sign declaration from ``config`` (its `sign` keyword
        just shifted): the LALR loop's after the declaration's reduction, which the next token
        triggers, with the keywords of the state its closing brace was shifted to."""
        probe = config
        for kind in ("NAME", "LBRACE", "IMAGE", "LBRACE", "NAME", "RBRACE", "RBRACE"):
            step = probe.steps.get(kind) or self._compile(probe, kind)
            assert step is not None, kind  # a valid declaration
            probe = step[1]
        below = config.stack[:-1]
        read = config.sign_read = self._config((*below, below[-1]["sign_def"]), probe.lexed)
        return read

    def _compile(self, config: _Config, kind: str) -> tuple[Any, ...] | None:
        """The step of a ``kind`` token from ``config`` (None: a syntax error there): the
        reductions and the shift of the LALR loop, run on the states alone, their work on the
        value stack written out as ``step(values, value, line, column)``."""
        pushed = self.tables[2]
        stack = list(config.stack)
        code: list[str] = []
        names: dict[str, Any] = {"new": str.__new__, "Token": _Token}

        def bound(value: Any) -> str:
            name = f"f{len(names)}"
            names[name] = value
            return name

        while True:
            action = stack[-1].get(kind)
            if action is None:
                return None
            if action.__class__ is tuple:  # reduce
                callback, size, popped, origin = action
                if size:
                    del stack[-size:]
                if callback is _APPEND:
                    code.append("item = values.pop()")
                    code.append("values[-1].append(item)")
                elif callback is None:
                    pass  # the value stays
                elif hasattr(callback, "shape"):  # a reduction of _children: its shaping inlined
                    parts, result, builder = callback.shape
                    # the children read in place: c[i] is values[i - popped]
                    code.append("f = [" + _CHILD.sub(lambda m: f"values[{int(m.group(1)) - popped}]", parts) + "]")
                    if popped:
                        code.append(f"del values[-{popped}:]")
                    code.append(f"values.append({result.replace('builder', bound(builder))})")
                elif popped == 1:
                    code.append(f"values[-1] = {bound(callback)}([values[-1]])")
                elif popped:
                    code.append(f"children = values[-{popped}:]")
                    code.append(f"del values[-{popped}:]")
                    code.append(f"values.append({bound(callback)}(children))")
                else:
                    code.append(f"values.append({bound(callback)}([]))")
                stack.append(stack[-1][origin])
            elif action.__class__ is dict:  # shift
                stack.append(action)
                lexed = action
                if kind in pushed:
                    code.append("token = new(Token, value)")
                    code.append(f"token.type = {kind!r}")
                    code.append("token.line = token.end_line = line")
                    code.append("token.column = column")
                    code.append("values.append(token)")
                break
            else:  # shift a leaf and reduce it
                leaf, actions, lexed, then = action
                node = f"{bound(leaf)}(value, line, column, line)"
                for callback in then:
                    node = f"{bound(callback)}([{node}])"
                code.append(f"values.append({node})")
                stack.append(actions)
                break
        function = None  # a shift that keeps no value (punctuation) has nothing to do
        if code:
            body = "".join(f"    {line}\n" for line in code)
            exec(f"def step(values, value, line, column):\n{body}", names)
            function = names["step"]
        target = self._config(tuple(stack), lexed)
        step = (function, target, target.steps, lexed)
        config.steps[kind] = step
        return step

    def parse(self, text: str, start: int = 0, end: int | None = None, line: int = 1) -> Any | None:
        """The transformed tree of ``text[start:end]`` (``line``: the line number at ``start``),
        or None at the first syntax problem: the lark parser then re-parses for its exact error.
        """
        pushed, end_actions = self.tables[2], self.tables[1]
        keywords, rest, compile_step = self.lexer.keywords, self.lexer.rest.match, self._compile
        values: list[Any] = []
        end = len(text) if end is None else end
        line_start = text.rfind("\n", 0, start) + 1
        count, find = text.count, text.find
        newline = find("\n", start)  # the next line break not yet counted (tokens never span one)
        if newline < 0:
            newline = end
        config = self.start
        steps, lexed = config.steps, config.lexed
        value, column = None, 0  # what a step of a token without a value is given (it reads neither)
        signs, match = self.signs, self.lexer.stream.match
        pos = start
        # The scan goes on from where the last token, or a whole sign declaration, ends: the
        # pattern matches at every position (one character is NO_TOKEN when nothing else does).
        while pos < end:
            found: Any = match(text, pos, end)
            pos = found.end()
            kind: str = found.lastgroup  # every alternative is a named group
            if kind in pushed:
                begin = found.start(kind)
                value = found.group(kind)
                if kind == "NAME":
                    keyword = keywords.get(value)
                    if keyword is not None and keyword in lexed:
                        kind = keyword
                if begin > newline:  # the token is past the next line break: count the lines
                    line += count("\n", newline, begin)
                    line_start = text.rfind("\n", newline, begin) + 1
                    newline = find("\n", begin)
                    if newline < 0:
                        newline = end
                column = begin - line_start + 1
            step = steps.get(kind)
            if step is None:
                if kind == NO_TOKEN:
                    if rest(text, found.start(), end).end() == end:  # type: ignore[union-attr]
                        break  # only white space and comments are left
                    return None
                step = compile_step(config, kind)
                if step is None:
                    return None
            function, config, steps, lexed = step
            if function is not None:
                function(values, value, line, column)
                if config.after_sign:
                    read = signs.read(text, pos, end, line, line_start, column)
                    if read is not None:
                        # the `sign` token's value becomes the declaration's node, and the
                        # stack is the one its reduction leaves (see _sign_read)
                        values[-1], pos = read
                        config = config.sign_read or self._sign_read(config)
                        steps, lexed = config.steps, config.lexed
        return _end_of_input(list(config.stack), values, config.stack[-1], end_actions)


def _end_of_input(
    stack: list[dict[str, Any]],
    values: list[Any],
    actions: dict[str, Any],
    end_actions: dict[str, Any],
) -> Any | None:
    """The reductions of :meth:`FastParser.parse` at the end of the input (the ``$END``
    actions from the state stack ``stack``); None if the input cannot end here."""
    while True:
        action = actions.get("$END")
        if action is None or action.__class__ is not tuple:
            return None
        callback, size, popped, origin = action
        if size:
            del stack[-size:]
        if callback is None:
            pass
        elif callback is _APPEND:
            item = values.pop()
            values[-1].append(item)
        elif popped:
            children = values[-popped:]
            del values[-popped:]
            values.append(callback(children))
        else:
            values.append(callback([]))
        actions = stack[-1][origin]
        stack.append(actions)
        if actions is end_actions:
            return values[-1]


__all__ = ["NO_TOKEN", "FastParser", "SignLexer"]
