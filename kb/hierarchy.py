"""The action hierarchy: an action, the agent's personal meanings for it, their operators and sub-actions.

An agent performs an action through one of its own meanings; a meaning ends in an operator
(``path lian(...)``, ``skill destroy``, ``message``) or decomposes into sub-actions, each performed
again through the agent's own meanings (the paper's Table 1: ``"move 1"`` = ``"move 3"`` then
``"move 3"``). This module derives that hierarchy, twice over the same rules:

* :func:`action_tree` - all of it below an action, every alternative meaning, as a networkx tree
  (:meth:`kb.graph.SignGraph.action_hierarchy`, for queries and reports);
* :func:`activation_path` - the walk of one ground action down to its operators: at each level
  the first own meaning whose types hold for the bindings (the S-step's top-down activation,
  :func:`engine.activation.expand`).

Examples
--------
>>> from kb.graph import SignGraph
>>> from kb.model import ActionCall, KnowledgeBase, Meaning, Operator, Sign
>>> step = Sign("step", meanings=(Meaning("A1", "step", operator=Operator("path", "lian")),))
>>> walk = Sign("walk", meanings=(Meaning("A1", "walk", steps=(ActionCall("step"), ActionCall("step"))),))
>>> kb = KnowledgeBase("A1", (step, walk), ())
>>> [(level.depth, level.action, level.operator is not None)
...  for level in activation_path(kb, "walk", (), walk.meanings[0], SignGraph.of_kb(kb))]
[(0, 'walk', False), (1, 'step', False), (2, 'step', True), (1, 'step', False), (2, 'step', True)]
>>> sorted(n for n in action_tree("A1", "walk", kb.own_meanings, kb.__contains__) if n[0] == "action")
[('action', 'step'), ('action', 'walk')]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from kb.model import (
    ActionCall,
    KnowledgeBase,
    Literal,
    Meaning,
    Operator,
    Parameter,
    SignLink,
    Value,
    Variable,
)
from kb.situations import format_call

if TYPE_CHECKING:
    import networkx as nx

Bindings = tuple[tuple[str, str], ...]


class HasType(Protocol):
    """The type query a meaning's ``where`` clauses need (:meth:`kb.graph.SignGraph.has_type`)."""

    def has_type(self, name: str, type_name: str) -> bool: ...


def operator_label(operator: Operator) -> str:
    """The operator as written in ``.sign`` text, for traces and reports.

    Parameters
    ----------
    operator : Operator
        A path planner call, a skill or a message.

    Returns
    -------
    str
        ``kind name(key=value, ...)``; the parentheses only when there are arguments.

    Examples
    --------
    >>> operator_label(Operator("path", "lian", (("alpha", 30), ("delta", 4))))
    'path lian(alpha=30, delta=4)'
    >>> operator_label(Operator("skill", "destroy")), operator_label(Operator("message", "message"))
    ('skill destroy', 'message')
    """
    # a message meaning is named after its kind: "message", not "message message"
    head = f"{operator.kind} {operator.name}" if operator.name not in ("", operator.kind) else operator.kind
    if not operator.arguments:
        return head
    arguments = ", ".join(f"{key}={value_text(value, number_label)}" for key, value in operator.arguments)
    return f"{head}({arguments})"


def number_label(value: float) -> str:
    """A number of a label (reports, traces, diagnostics) as ``.sign`` text writes it: a whole
    number without ``.0``, any other as :func:`number_text` (the shortest text that reads back as
    the same float, what the file said: ``33.3333``, not a rounding of it; ``1e-07``, not ``0``;
    infinity ``1e999``); NaN, which no text reads back as, is ``nan``.

    Examples
    --------
    >>> number_label(30.0), number_label(4), number_label(33.3333), number_label(1e-7), number_label(float("inf"))
    ('30', '4', '33.3333', '1e-07', '1e999')
    """
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))  # alpha=30.0 reads as written: alpha=30
    if isinstance(value, float) and math.isnan(value):
        return "nan"  # a label says what the value is; no .sign text reads back as it
    return number_text(value)


def number_text(value: float) -> str:
    """A number as ``.sign`` text that reads back as the very same number.

    An int is its digits; a float its shortest ``repr``, which always has a point or an exponent,
    so that it reads back as a float (``30.0``, ``-0.0``, ``1e-07``, ``1e+16``); infinity is
    ``1e999`` (a literal too large for a float reads as infinity, and none reads as ``inf``).

    Raises
    ------
    ValueError
        For NaN: no number literal reads as NaN.

    Examples
    --------
    >>> number_text(30), number_text(30.0), number_text(1e-7), number_text(float("-inf"))
    ('30', '30.0', '1e-07', '-1e999')
    """
    if isinstance(value, float):
        if math.isinf(value):
            return "1e999" if value > 0 else "-1e999"
        if math.isnan(value):
            raise ValueError("NaN has no .sign text: no number literal reads as NaN")
        return repr(value)
    return str(int(value))


def quoted(text: str, quote: str = '"') -> str:
    """``text`` between ``quote`` characters, with backslashes and quotes escaped, as ``.sign``
    writes a name, a string value (``"``) or a text literal (``'``).

    Raises
    ------
    ValueError
        For a line break: a quoted string of ``.sign`` ends at the line's end.

    Examples
    --------
    >>> print(quoted('say "hi"'), quoted("it's", "'"))
    "say \\"hi\\"" 'it\\'s'
    """
    if "\n" in text or "\r" in text:
        raise ValueError(f"{text!r} has no .sign text: a quoted string cannot hold a line break")
    escaped = text.replace("\\", "\\\\").replace(quote, "\\" + quote)
    return f"{quote}{escaped}{quote}"


def value_text(value: Value, number: Callable[[float], str] = number_text) -> str:
    """A ``param`` or operator argument value as ``.sign`` text that reads back as the same
    value: ``true``/``false``, a string in double quotes, a number (:func:`number_text`) or a
    tuple of numbers. The pretty-printer writes values with it, the labels of operators and the
    checker's diagnostics too, with ``number`` :func:`number_label` (``alpha=30`` for 30.0: the
    same number, without the point that keeps it a float).

    Raises
    ------
    ValueError
        For a value no ``.sign`` text reads back as (NaN, a string with a line break).

    Examples
    --------
    >>> value_text(True), value_text("greedy"), value_text((30, 45.5)), value_text(float("inf"))
    ('true', '"greedy"', '(30, 45.5)', '1e999')
    >>> value_text((30.0, 45.5)), value_text((30.0, 45.5), number_label)
    ('(30.0, 45.5)', '(30, 45.5)')
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return quoted(value)
    if isinstance(value, tuple):
        return "(" + ", ".join(number(v) for v in value) + ")"
    return number(value)


def action_tree(
    agent: str,
    action: str,
    meanings_of: Callable[[str], tuple[Meaning, ...]],
    defined: Callable[[str], bool],
) -> nx.DiGraph[tuple[Any, ...]]:
    """The whole action hierarchy below ``action`` for ``agent``.

    ``meanings_of(name)`` gives the agent's own meanings for an action, ``defined(name)``
    whether its view has a sign of that name; the tree's nodes and edges are those of
    :meth:`kb.graph.SignGraph.action_hierarchy`, which documents them.

    Raises
    ------
    ValueError
        The decompositions are cyclic; the error names the cycle.

    Examples
    --------
    >>> tree = action_tree("A1", "wait", lambda name: (), lambda name: False)
    >>> dict(tree.nodes[("action", "wait")])
    {'kind': 'action', 'action': 'wait', 'own': False, 'defined': False}
    """
    import networkx as nx  # networkx takes a while to import: only when a tree is asked for

    tree: nx.DiGraph[tuple[Any, ...]] = nx.DiGraph(root=("action", action))

    def expand(name: str) -> Iterator[str]:
        # Adds the node of ``name`` with its meanings and operators; yields its sub-actions.
        own = meanings_of(name)
        node = ("action", name)
        tree.add_node(node, kind="action", action=name, own=bool(own), defined=defined(name))
        for index, meaning in enumerate(own):
            meaning_node = ("meaning", name, index)
            tree.add_node(meaning_node, kind="meaning", action=name, agent=agent, index=index, meaning=meaning)
            tree.add_edge(node, meaning_node, kind="meaning")
            if meaning.operator is not None:
                operator_node = ("operator", name, index)
                tree.add_node(
                    operator_node, kind="operator", operator=meaning.operator, label=operator_label(meaning.operator)
                )
                tree.add_edge(meaning_node, operator_node, kind="operator")
            calls: dict[str, list[tuple[int, ActionCall]]] = {}
            for position, call in enumerate(meaning.steps):
                calls.setdefault(call.action, []).append((position, call))
            for sub, occurrences in calls.items():
                tree.add_edge(
                    meaning_node,
                    ("action", sub),
                    kind="step",
                    positions=tuple(p for p, _ in occurrences),
                    calls=tuple(c for _, c in occurrences),
                )
                yield sub

    # Iterative depth-first search: decomposition chains may be deeper than Python's stack.
    done: set[str] = set()
    path = [action]
    on_path = {action}
    pending = [expand(action)]
    while pending:
        sub = next(pending[-1], None)
        if sub is None:
            pending.pop()
            finished = path.pop()
            on_path.discard(finished)
            done.add(finished)
            continue
        if sub in on_path:
            cycle = path[path.index(sub) :] + [sub]
            raise ValueError(f"{agent}'s decomposition of {action!r} is cyclic: " + " -> ".join(repr(a) for a in cycle))
        if sub in done:
            continue
        path.append(sub)
        on_path.add(sub)
        pending.append(expand(sub))
    return tree


@dataclass(frozen=True)
class Level:
    """One level of an activation path: an action performed through ``meaning``, or (``operator``
    set) the operator that meaning ends in. ``depth`` 0 is the ground action itself."""

    action: str
    bindings: Bindings
    meaning: Meaning
    operator: Operator | None
    depth: int


def sub_bindings(kb: KnowledgeBase, call: ActionCall, bindings: Mapping[str, str]) -> Bindings:
    """The sub-action's parameters bound positionally to the call's arguments.

    Examples
    --------
    >>> from kb.model import CausalMatrix, Parameter, Sign, Significance
    >>> go = Sign("go", significance=(Significance("go", (Parameter("a"), Parameter("to")), CausalMatrix((), ())),))
    >>> sub_bindings(KnowledgeBase("A1", (go,), ()), ActionCall("go", (Variable("x"), SignLink("X1"))), {"x": "A1"})
    (('a', 'A1'), ('to', 'X1'))
    """
    values: list[str | None] = []
    for feature in call.arguments:
        if isinstance(feature, Variable):
            values.append(bindings.get(feature.name))
        elif isinstance(feature, SignLink):
            values.append(feature.name)
        elif isinstance(feature, Literal):
            values.append(str(feature.value))
        else:
            values.append(None)
    parameters: tuple[Parameter, ...] = ()
    if call.action in kb:
        for significance in kb.sign(call.action).significance:
            if significance.action == call.action:
                parameters = significance.parameters
                break
    return tuple((parameter.name, value) for parameter, value in zip(parameters, values) if value is not None)


def meaning_holds(meaning: Meaning, bindings: Mapping[str, str], types: HasType) -> bool:
    """Whether the bound values have the types the meaning's parameters and ``where`` name."""
    checks = [(p.name, p.type) for p in meaning.parameters]
    checks += [(c.variable, c.type) for c in meaning.constraints]
    for name, type_name in checks:
        value = bindings.get(name)
        if value is not None and type_name is not None and not types.has_type(value, type_name):
            return False
    return True


def activation_path(
    kb: KnowledgeBase,
    action: str,
    bindings: Bindings,
    meaning: Meaning,
    types: HasType,
) -> tuple[Level, ...]:
    """The levels from ``action`` performed through ``meaning`` down to operators, pre-order.

    A decomposed meaning's sub-actions are bound positionally (:func:`sub_bindings`) and each is
    performed through the first of the agent's own meanings for it whose types hold
    (:func:`meaning_holds`, asking ``types``).

    Raises
    ------
    ValueError
        When a sub-action has no applicable own meaning, or decompositions form a cycle.
    """
    result: list[Level] = []
    _walk(kb, types, result, action, bindings, meaning, 0, ())
    return tuple(result)


def _walk(
    kb: KnowledgeBase,
    types: HasType,
    result: list[Level],
    name: str,
    bound: Bindings,
    chosen: Meaning,
    depth: int,
    active: tuple[str, ...],
) -> None:
    # A module function, not a closure: a recursive closure is a reference cycle that only the
    # cyclic collector frees.
    if name in active:
        raise ValueError(f"{kb.agent}: the meanings of {' -> '.join((*active, name))} form a cycle")
    result.append(Level(name, bound, chosen, None, depth))
    if chosen.operator is not None:
        result.append(Level(name, bound, chosen, chosen.operator, depth + 1))
        return
    values = dict(bound)
    for call in chosen.steps:
        sub = sub_bindings(kb, call, values)
        options = [m for m in kb.own_meanings(call.action) if meaning_holds(m, dict(sub), types)]
        if not options:
            raise ValueError(
                f"{kb.agent} has no meaning of its own for {format_call(call.action, sub)}, a part of {name}"
            )
        _walk(kb, types, result, call.action, sub, options[0], depth + 1, (*active, name))


__all__ = [
    "HasType",
    "Level",
    "action_tree",
    "activation_path",
    "meaning_holds",
    "number_label",
    "number_text",
    "operator_label",
    "quoted",
    "sub_bindings",
    "value_text",
]
