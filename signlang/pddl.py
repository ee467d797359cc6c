"""PDDL domains and problems read into a sign world (one implicit agent, no workspace).

The supported fragment is STRIPS with ``:typing`` (type hierarchies), ``:negative-preconditions``
and ``:equality``: constants, objects, ``=`` in preconditions. Anything else
(``:conditional-effects``, ``:fluents``, quantifiers, durative actions, ``either`` types, …) is a
``FILE:LINE:COL: error: unsupported requirement …``: never a wrong model. PDDL is
case-insensitive, so every name is folded to lower case.

The world has one sign per type (``isa`` its parent type, ``object`` at the root), per object and
constant (``isa`` its type), per predicate and per action; an action's significance is an ordered
procedural matrix (:class:`kb.Pattern` columns: positive preconditions => add effects, the
negative preconditions in ``absent``, the delete effects in ``deletes``, ``=`` in
``equalities``). The one agent has a ``skill`` meaning for every action; the initial state is the
world's facts and the goal its goal. Variables are renamed to ``.sign`` identifiers (``?loc-from``
becomes ``?loc_from``).

Why one module of this size: reading PDDL is one pass over one s-expression tree; the
requirement checks, the type hierarchy, the domain and problem readers and the translation into
the model share the reader's positions and diagnostics. The writer of the equivalent ``.sign``
text (:func:`sign_text`) is that translation's inverse over the same fragment, kept beside it so
that a construct the reader learns is written back too (``signworld convert``).

Examples
--------
>>> domain = '''(define (domain d) (:requirements :strips)
...   (:predicates (on ?x ?y) (clear ?x))
...   (:action put :parameters (?x ?y)
...     :precondition (and (clear ?y) (not (= ?x ?y)))
...     :effect (and (on ?x ?y) (not (clear ?y)))))'''
>>> problem = '(define (problem p) (:domain d) (:objects A b) (:init (clear b)) (:goal (on a b)))'
>>> world = world_from_text(domain, problem)
>>> world.goal, world.agent_names
((Atom('on', 'a', 'b'),), ('planner',))
>>> try:
...     world_from_text(domain.replace(":strips", ":fluents"), problem)
... except SignError as error:
...     print(error.diagnostics[0].header())
domain.pddl:1:35: error: unsupported requirement :fluents
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import cast

import lark
from lark import Lark, Token

import kb
from signlang.cache import cached_lark
from signlang.diagnostics import Diagnostic, SignError

GRAMMAR_PATH = Path(__file__).with_name("pddl.lark")
SUPPORTED_REQUIREMENTS = frozenset({":strips", ":typing", ":negative-preconditions", ":equality"})
ROOT_TYPE = "object"
AGENT_NAME = "planner"

#: cognitive parameters of the implicit agent: a classical task is planned to the end
PDDL_PARAMETERS: tuple[tuple[str, kb.Value], ...] = (
    ("search", "satisficing"),
    ("max_depth", 100_000),
    ("max_expansions", 100_000_000),
)

_UNSUPPORTED_WORDS = {
    "or": ":disjunctive-preconditions",
    "imply": ":disjunctive-preconditions",
    "exists": ":existential-preconditions",
    "forall": ":universal-preconditions",
    "when": ":conditional-effects",
    "either": "either (union types)",
    "increase": ":fluents",
    "decrease": ":fluents",
    "assign": ":fluents",
    "scale-up": ":fluents",
    "scale-down": ":fluents",
}
_IDENTIFIER = re.compile(r"[^A-Za-z0-9_]")


# ---- s-expressions with positions ----------------------------------------------------------


@dataclass(frozen=True)
class _Sym:
    """A token: its kind (SYMBOL, VARIABLE, KEYWORD, NUMBER, DASH, EQUALS), lower-cased text."""

    kind: str
    text: str
    line: int
    column: int


@dataclass(frozen=True)
class _List:
    items: tuple[_Sym | _List, ...]
    line: int
    column: int


_Item = _Sym | _List


class _Build(lark.Transformer):  # type: ignore[type-arg]
    """Builds the s-expressions while parsing (no parse tree): tokens lower-cased."""

    # the rule is named list: within the class the builtin is spelt Sequence
    def list(self, children: Sequence[Token | _List]) -> _List:
        opening = children[0]
        assert isinstance(opening, Token)
        return _List(tuple(_item(c) for c in children[1:-1]), opening.line or 0, opening.column or 0)

    def start(self, children: Sequence[Token | _List]) -> tuple[_Sym | _List, ...]:
        return tuple(_item(c) for c in children)


def _item(child: Token | _List) -> _Sym | _List:
    if isinstance(child, Token):
        return _Sym(child.type, str(child).lower(), child.line or 0, child.column or 0)
    return child


@lru_cache(maxsize=1)
def _parser() -> Lark:
    # Built once per process; the analysed grammar is cached as the .sign one is (see
    # signlang.cache.cached_lark): loading it is much quicker than analysing it again.
    grammar = GRAMMAR_PATH.read_text(encoding="utf-8")
    options: dict[str, object] = dict(parser="lalr", lexer="basic", transformer=_Build())
    return cached_lark(grammar, "pddl\0" + grammar, **options)


class _Reader:
    """One file's s-expressions and the diagnostics about them."""

    def __init__(self, text: str, filename: str) -> None:
        self.text = text
        self.filename = filename
        try:
            tree = _parser().parse(text)
        except lark.exceptions.UnexpectedInput as error:
            line, column = getattr(error, "line", 0) or 0, getattr(error, "column", 0) or 0
            token = getattr(error, "token", None)
            if isinstance(error, lark.exceptions.UnexpectedEOF) or (token is not None and token.type == "$END"):
                message = "unexpected end of file (an unclosed '(')"
            elif isinstance(error, lark.exceptions.UnexpectedToken) and error.token == ")":
                message = "unexpected ')' (no '(' to close)"
            else:
                message = (
                    f"unexpected character {text[error.pos_in_stream or 0]!r}"
                    if isinstance(error, lark.exceptions.UnexpectedCharacters)
                    else "syntax error"
                )
            raise self.error_at(line, column, message) from None
        # the transformer ran during the parse: the result is start's tuple, not a tree
        self.items: tuple[_Item, ...] = cast(tuple[_Item, ...], tree)

    def error_at(self, line: int, column: int, message: str) -> SignError:
        return SignError([Diagnostic(self.filename, line, column, message)], {self.filename: self.text})

    def error(self, item: _Item, message: str) -> SignError:
        return self.error_at(item.line, item.column, message)

    def unsupported(self, item: _Item, what: str) -> SignError:
        return self.error(item, f"unsupported requirement {what}")

    # -- small readers --------------------------------------------------------------------

    def symbol(self, item: _Item, what: str) -> str:
        if not isinstance(item, _Sym) or item.kind != "SYMBOL":
            raise self.error(item, f"expected {what}")
        return item.text

    def head(self, item: _Item) -> str:
        """The first word of a list (``and``, ``not``, a keyword, a predicate), '' if none."""
        if isinstance(item, _List) and item.items and isinstance(item.items[0], _Sym):
            return item.items[0].text
        return ""

    def typed_list(self, items: Sequence[_Item], kind: str, what: str) -> list[tuple[_Sym, str]]:
        """``a b - t c`` -> ``[(a, t), (b, t), (c, object)]`` (``kind``: SYMBOL or VARIABLE)."""
        result: list[tuple[_Sym, str]] = []
        pending: list[_Sym] = []
        i = 0
        while i < len(items):
            item = items[i]
            if isinstance(item, _Sym) and item.kind == "DASH":
                if not pending or i + 1 >= len(items):
                    raise self.error(item, f"expected {what} before and a type after '-'")
                type_item = items[i + 1]
                if isinstance(type_item, _List) and self.head(type_item) == "either":
                    raise self.unsupported(type_item, "either (union types)")
                type_name = self.symbol(type_item, "a type name after '-'")
                result.extend((p, type_name) for p in pending)
                pending = []
                i += 2
                continue
            if not isinstance(item, _Sym) or item.kind != kind:
                raise self.error(item, f"expected {what}")
            pending.append(item)
            i += 1
        result.extend((p, ROOT_TYPE) for p in pending)
        return result

    def sections(self, define: _List, kind: str) -> tuple[str, Iterator[_List]]:
        """The name of ``(define (kind NAME) ...)`` and its sections."""
        if self.head(define) != "define" or len(define.items) < 2:
            raise self.error(define, f"expected (define ({kind} NAME) ...)")
        header = define.items[1]
        if self.head(header) != kind or not isinstance(header, _List) or len(header.items) != 2:
            raise self.error(header, f"expected ({kind} NAME)")
        name = self.symbol(header.items[1], f"the {kind} name")
        sections = []
        for section in define.items[2:]:
            if (
                not isinstance(section, _List)
                or not section.items
                or not isinstance(section.items[0], _Sym)
                or section.items[0].kind != "KEYWORD"
            ):
                raise self.error(section, "expected a section such as (:action ...)")
            sections.append(section)
        return name, iter(sections)

    def single_define(self, kind: str) -> _List:
        lists = [item for item in self.items if isinstance(item, _List)]
        stray = [item for item in self.items if not isinstance(item, _List)]
        if stray:
            raise self.error(stray[0], f"expected (define ({kind} NAME) ...)")
        if len(lists) != 1:
            where = lists[1] if lists else None
            if where is None:
                raise self.error_at(0, 0, f"no (define ({kind} NAME) ...) in the file")
            raise self.error(where, "expected one (define ...) per file")
        return lists[0]


# ---- the domain and the problem --------------------------------------------------------------


@dataclass(frozen=True)
class Literal:
    """``(pred args)`` or ``(not (pred args))``; ``pred`` is ``=`` for an equality."""

    positive: bool
    predicate: str
    arguments: tuple[str, ...]  # variables keep their '?'


@dataclass(frozen=True)
class Action:
    name: str
    parameters: tuple[tuple[str, str], ...]  # (?variable, type)
    preconditions: tuple[Literal, ...]
    effects: tuple[Literal, ...]


@dataclass
class Domain:
    name: str
    requirements: frozenset[str] = frozenset()
    types: dict[str, str] = field(default_factory=dict)  # type -> parent
    constants: dict[str, str] = field(default_factory=dict)  # name -> type
    predicates: dict[str, int] = field(default_factory=dict)  # name -> arity
    actions: list[Action] = field(default_factory=list)


@dataclass
class Problem:
    name: str
    domain: str
    objects: dict[str, str]
    init: tuple[tuple[str, tuple[str, ...]], ...]
    goal: tuple[tuple[str, tuple[str, ...]], ...]


def _requirements(reader: _Reader, section: _List) -> frozenset[str]:
    found = set()
    for item in section.items[1:]:
        if not isinstance(item, _Sym) or item.kind != "KEYWORD":
            raise reader.error(item, "expected a requirement such as :strips")
        if item.text not in SUPPORTED_REQUIREMENTS:
            raise reader.unsupported(item, item.text)
        found.add(item.text)
    return frozenset(found)


def read_domain(text: str, filename: str = "domain.pddl") -> Domain:
    """The domain of a PDDL domain file.

    Raises
    ------
    signlang.SignError
        ``FILE:LINE:COL: error: …`` for a syntax error, an unsupported requirement or construct,
        an undeclared type, predicate or variable.
    """
    reader = _Reader(text, filename)
    name, sections = reader.sections(reader.single_define("domain"), "domain")
    domain = Domain(name)
    pending_actions: list[_List] = []
    for section in sections:
        keyword = section.items[0]
        assert isinstance(keyword, _Sym)
        if keyword.text == ":requirements":
            domain.requirements = _requirements(reader, section)
        elif keyword.text == ":types":
            for item, parent in reader.typed_list(section.items[1:], "SYMBOL", "a type name"):
                if item.text == ROOT_TYPE:
                    continue
                domain.types[item.text] = parent
        elif keyword.text == ":constants":
            for item, type_name in reader.typed_list(section.items[1:], "SYMBOL", "a constant"):
                domain.constants[item.text] = type_name
        elif keyword.text == ":predicates":
            for declaration in section.items[1:]:
                if not isinstance(declaration, _List) or not declaration.items:
                    raise reader.error(declaration, "expected a predicate such as (on ?x ?y)")
                predicate = reader.symbol(declaration.items[0], "a predicate name")
                arguments = reader.typed_list(declaration.items[1:], "VARIABLE", "a variable")
                domain.predicates[predicate] = len(arguments)
        elif keyword.text == ":action":
            pending_actions.append(section)
        elif keyword.text in (":functions", ":durative-action", ":derived", ":constraints"):
            raise reader.unsupported(keyword, keyword.text)
        else:
            raise reader.error(keyword, f"unknown domain section {keyword.text}")
    for parent in set(domain.types.values()):
        # PDDL allows a parent type that is never declared itself: it hangs below object
        if parent != ROOT_TYPE and parent not in domain.types:
            domain.types[parent] = ROOT_TYPE
    seen: set[str] = set()
    for section in pending_actions:
        action = _action(reader, domain, section)
        if action.name in seen:
            raise reader.error(section, f"action {action.name} is defined twice")
        seen.add(action.name)
        domain.actions.append(action)
    _check_cycles(reader, domain)
    return domain


def _check_cycles(reader: _Reader, domain: Domain) -> None:
    for start in domain.types:
        seen = {start}
        current = domain.types[start]
        while current != ROOT_TYPE:
            if current in seen:
                raise reader.error_at(0, 0, f"the types of {start} form a cycle")
            seen.add(current)
            current = domain.types.get(current, ROOT_TYPE)


def _known_type(reader: _Reader, domain: Domain, item: _Sym, type_name: str) -> None:
    if type_name != ROOT_TYPE and type_name not in domain.types:
        raise reader.error(item, f"undeclared type {type_name}")


def _action(reader: _Reader, domain: Domain, section: _List) -> Action:
    name = reader.symbol(section.items[1] if len(section.items) > 1 else section, "the action name")
    parameters: list[tuple[str, str]] = []
    preconditions: list[Literal] = []
    effects: list[Literal] = []
    items = section.items[2:]
    if len(items) % 2:
        raise reader.error(items[-1], "expected :parameters, :precondition and :effect pairs")
    for key, value in zip(items[::2], items[1::2]):
        if not isinstance(key, _Sym) or key.kind != "KEYWORD":
            raise reader.error(key, "expected :parameters, :precondition or :effect")
        if key.text == ":parameters":
            if not isinstance(value, _List):
                raise reader.error(value, "expected a parameter list such as (?x ?y - block)")
            for variable, type_name in reader.typed_list(value.items, "VARIABLE", "a variable"):
                _known_type(reader, domain, variable, type_name)
                parameters.append((variable.text, type_name))
        elif key.text == ":precondition":
            preconditions.extend(_formula(reader, value, effect=False))
        elif key.text == ":effect":
            effects.extend(_formula(reader, value, effect=True))
        else:
            raise (
                reader.unsupported(key, key.text)
                if key.text in (":duration", ":condition")
                else reader.error(key, f"unknown action part {key.text}")
            )
    names = {variable for variable, _ in parameters}
    if len(names) != len(parameters):
        raise reader.error(section, f"action {name}: a parameter is declared twice")
    for literal, item in _walk_literals(reader, section):
        for argument, where in zip(literal.arguments, item.items[1:]):
            if argument.startswith("?") and argument not in names:
                raise reader.error(where, f"action {name}: undeclared variable {argument}")
            if not argument.startswith("?") and argument not in domain.constants:
                raise reader.error(where, f"action {name}: undeclared constant {argument}")
        if literal.predicate != "=":
            arity = domain.predicates.get(literal.predicate)
            if arity is None:
                raise reader.error(item, f"undeclared predicate {literal.predicate}")
            if arity != len(literal.arguments):
                raise reader.error(item, f"{literal.predicate} takes {arity} argument(s), not {len(literal.arguments)}")
    return Action(name, tuple(parameters), tuple(preconditions), tuple(effects))


def _walk_literals(reader: _Reader, section: _List) -> Iterator[tuple[Literal, _List]]:
    """Every atom of an action's formulas, with its list (for positions)."""
    items = section.items[2:]
    for key, value in zip(items[::2], items[1::2]):
        if isinstance(key, _Sym) and key.text in (":precondition", ":effect"):
            yield from _atoms(reader, value)


def _atoms(reader: _Reader, item: _Item) -> Iterator[tuple[Literal, _List]]:
    if not isinstance(item, _List) or not item.items:
        return
    head = reader.head(item)
    if head in ("and", "not"):
        for inner in item.items[1:]:
            yield from _atoms(reader, inner)
        return
    yield _atom(reader, item, True), item


def _atom(reader: _Reader, item: _List, positive: bool) -> Literal:
    first = item.items[0]
    if isinstance(first, _Sym) and first.kind == "EQUALS":
        predicate = "="
    else:
        predicate = reader.symbol(first, "a predicate name")
    arguments = []
    for argument in item.items[1:]:
        if not isinstance(argument, _Sym) or argument.kind not in ("SYMBOL", "VARIABLE"):
            raise reader.error(argument, "expected a variable or a constant")
        arguments.append(argument.text)
    if predicate == "=" and len(arguments) != 2:
        raise reader.error(item, "(= ...) takes two arguments")
    return Literal(positive, predicate, tuple(arguments))


def _formula(reader: _Reader, item: _Item, *, effect: bool) -> list[Literal]:
    """A conjunction of literals; any other connective is an unsupported requirement."""
    if not isinstance(item, _List):
        raise reader.error(item, "expected a formula in parentheses")
    if not item.items:
        return []
    head = reader.head(item)
    if head in _UNSUPPORTED_WORDS:
        raise reader.unsupported(item.items[0], f"{_UNSUPPORTED_WORDS[head]} ({head})")
    if head == "and":
        result = []
        for inner in item.items[1:]:
            result.extend(_formula(reader, inner, effect=effect))
        return result
    if head == "not":
        if len(item.items) != 2 or not isinstance(item.items[1], _List) or not item.items[1].items:
            raise reader.error(item, "expected (not (predicate ...))")
        inner = item.items[1]
        inner_head = reader.head(inner)
        if inner_head in _UNSUPPORTED_WORDS or inner_head in ("and", "not"):
            raise reader.unsupported(inner, ":disjunctive-preconditions (negated formula)")
        literal = _atom(reader, inner, False)
        if effect and literal.predicate == "=":
            raise reader.error(inner, "an effect cannot be an equality")
        return [Literal(False, literal.predicate, literal.arguments)]
    if isinstance(item.items[0], _Sym) and item.items[0].kind == "KEYWORD":
        raise reader.error(item.items[0], f"unexpected {item.items[0].text} in a formula")
    literal = _atom(reader, item, True)
    if effect and literal.predicate == "=":
        raise reader.error(item, "an effect cannot be an equality")
    return [literal]


def read_problem(text: str, domain: Domain, filename: str = "problem.pddl") -> Problem:
    """The problem of a PDDL problem file for ``domain`` (objects, init, goal checked)."""
    reader = _Reader(text, filename)
    name, sections = reader.sections(reader.single_define("problem"), "problem")
    domain_name = ""
    objects: dict[str, str] = dict(domain.constants)
    init: list[tuple[str, tuple[str, ...]]] = []
    goal: list[tuple[str, tuple[str, ...]]] = []
    for section in sections:
        keyword = section.items[0]
        assert isinstance(keyword, _Sym)
        if keyword.text == ":domain":
            domain_name = reader.symbol(section.items[1] if len(section.items) > 1 else keyword, "the domain name")
            if domain_name != domain.name:
                raise reader.error(section.items[1], f"the problem is for domain {domain_name}, not {domain.name}")
        elif keyword.text == ":requirements":
            _requirements(reader, section)
        elif keyword.text == ":objects":
            for item, type_name in reader.typed_list(section.items[1:], "SYMBOL", "an object"):
                _known_type(reader, domain, item, type_name)
                objects[item.text] = type_name
        elif keyword.text == ":init":
            for fact in section.items[1:]:
                if not isinstance(fact, _List) or not fact.items:
                    raise reader.error(fact, "expected a fact such as (on a b)")
                if (
                    reader.head(fact) in ("=", "not")
                    or isinstance(fact.items[0], _Sym)
                    and fact.items[0].kind == "EQUALS"
                ):
                    raise reader.unsupported(fact, ":fluents (or negation in :init)")
                init.append(_ground(reader, domain, objects, _atom(reader, fact, True), fact))
        elif keyword.text == ":goal":
            if len(section.items) != 2:
                raise reader.error(section, "expected (:goal FORMULA)")
            for literal in _formula(reader, section.items[1], effect=False):
                if not literal.positive or literal.predicate == "=":
                    raise reader.error(section.items[1], "unsupported requirement: negative or equality goals")
                goal.append(_ground(reader, domain, objects, literal, section.items[1]))
        elif keyword.text in (":metric", ":constraints", ":timed-initial-literals"):
            raise reader.unsupported(keyword, keyword.text)
        else:
            raise reader.error(keyword, f"unknown problem section {keyword.text}")
    if not domain_name:
        raise reader.error_at(0, 0, "the problem names no (:domain ...)")
    return Problem(name, domain_name, objects, tuple(dict.fromkeys(init)), tuple(dict.fromkeys(goal)))


def _ground(
    reader: _Reader, domain: Domain, objects: dict[str, str], literal: Literal, where: _Item
) -> tuple[str, tuple[str, ...]]:
    arity = domain.predicates.get(literal.predicate)
    if arity is None:
        raise reader.error(where, f"undeclared predicate {literal.predicate}")
    if arity != len(literal.arguments):
        raise reader.error(where, f"{literal.predicate} takes {arity} argument(s), not {len(literal.arguments)}")
    for argument in literal.arguments:
        if argument not in objects:
            raise reader.error(_token(where, argument) or where, f"undeclared object {argument}")
    return literal.predicate, literal.arguments


def _token(item: _Item, text: str) -> _Sym | None:
    """The first token spelled ``text`` inside ``item`` (to point at it)."""
    if isinstance(item, _Sym):
        return item if item.text == text else None
    for inner in item.items:
        found = _token(inner, text)
        if found is not None:
            return found
    return None


# ---- the sign world --------------------------------------------------------------------------


def _variable(name: str) -> kb.Variable:
    return kb.Variable(_IDENTIFIER.sub("_", name.lstrip("?")))


def _argument(name: str) -> kb.Feature:
    return _variable(name) if name.startswith("?") else kb.SignLink(name)


def _pattern(literal: Literal) -> kb.Pattern:
    return kb.Pattern(literal.predicate, tuple(_argument(a) for a in literal.arguments))


def _significance(action: Action) -> kb.Significance:
    renamed = [_variable(variable).name for variable, _ in action.parameters]
    if len(set(renamed)) != len(renamed):
        raise ValueError(f"action {action.name}: two parameters differ only by '-' and '_'")
    pre = [lit for lit in action.preconditions if lit.predicate != "="]
    eff = action.effects
    matrix = kb.CausalMatrix(
        conditions=tuple(dict.fromkeys(_pattern(lit) for lit in pre if lit.positive)),
        effects=tuple(dict.fromkeys(_pattern(lit) for lit in eff if lit.positive)),
        procedural=True,
        absent=tuple(dict.fromkeys(_pattern(lit) for lit in pre if not lit.positive)),
        deletes=tuple(dict.fromkeys(_pattern(lit) for lit in eff if not lit.positive)),
        equalities=tuple(
            dict.fromkeys(
                kb.Equality(_argument(lit.arguments[0]), _argument(lit.arguments[1]), not lit.positive)
                for lit in action.preconditions
                if lit.predicate == "="
            )
        ),
    )
    parameters = tuple(kb.Parameter(_variable(v).name, t) for v, t in action.parameters)
    return kb.Significance(action.name, parameters, matrix)


def build_world(domain: Domain, problem: Problem, *, filename: str = "problem.pddl") -> kb.World:
    """The sign world of a domain and a problem (see the module documentation)."""
    taken = set(domain.types) | set(problem.objects) | set(domain.predicates) | {ROOT_TYPE}
    taken |= {action.name for action in domain.actions}
    agent = AGENT_NAME
    counter = 1
    while agent in taken:
        counter += 1
        agent = f"{AGENT_NAME}_{counter}"
    clash = set(problem.objects) & (set(domain.types) | {ROOT_TYPE})
    if clash:
        raise SignError([Diagnostic(filename, 0, 0, f"{min(clash)} is both an object and a type")])
    signs: dict[str, kb.Sign] = {ROOT_TYPE: kb.Sign(ROOT_TYPE)}
    for type_name, parent in sorted(domain.types.items()):
        signs[type_name] = kb.Sign(type_name, isa=(parent,))
    for name, type_name in problem.objects.items():
        signs[name] = kb.Sign(name, isa=(type_name,))
    for predicate in domain.predicates:
        signs.setdefault(predicate, kb.Sign(predicate))
    for action in domain.actions:
        meaning = kb.Meaning(agent, action.name, operator=kb.Operator("skill", action.name))
        old = signs.get(action.name, kb.Sign(action.name))
        signs[action.name] = kb.Sign(old.name, old.isa, old.image, (_significance(action),), (meaning,))
    # what the others would know it can do: every action (as the .sign loader derives it)
    capabilities = tuple(kb.Capability(action.name) for action in domain.actions)
    spec = kb.AgentSpec(agent, "", (0.0, 0.0), capabilities, PDDL_PARAMETERS)
    return kb.World(
        signs=tuple(signs.values()),
        agents=(spec,),
        goal=tuple(kb.Atom(p, *args) for p, args in problem.goal),
        facts=tuple(kb.Atom(p, *args) for p, args in problem.init),
    )


def world_from_text(
    domain_text: str, problem_text: str, *, domain_file: str = "domain.pddl", problem_file: str = "problem.pddl"
) -> kb.World:
    """The sign world of PDDL domain and problem texts (see the module example)."""
    domain = read_domain(domain_text, domain_file)
    problem = read_problem(problem_text, domain, problem_file)
    try:
        return build_world(domain, problem, filename=problem_file)
    except ValueError as error:
        raise SignError([Diagnostic(domain_file, 0, 0, str(error))]) from None


def load_pddl(domain_path: str | os.PathLike[str], problem_path: str | os.PathLike[str]) -> kb.World:
    """The sign world of a PDDL domain file and problem file.

    Raises
    ------
    signlang.SignError
        A ``FILE:LINE:COL: error: …`` diagnostic (also for a file that cannot be read).
    """
    texts = []
    for path in (domain_path, problem_path):
        try:
            texts.append(Path(path).read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError) as error:
            reason = error.strerror if isinstance(error, OSError) else "not UTF-8 text"
            raise SignError([Diagnostic(str(path), 0, 0, f"cannot read the file: {reason}")]) from None
    return world_from_text(texts[0], texts[1], domain_file=str(domain_path), problem_file=str(problem_path))


# ---- the equivalent .sign text ----------------------------------------------------------------


def _feature_text(feature: kb.Feature) -> str:
    from signlang.fmt import name_text

    if isinstance(feature, kb.Variable):
        return f"?{feature.name}"
    if isinstance(feature, kb.SignLink):
        return name_text(feature.name)
    raise ValueError(f"a PDDL world has no {type(feature).__name__} feature")


def _column_text(column: kb.Column) -> str:
    from signlang.fmt import name_text

    if isinstance(column, kb.Pattern):
        arguments = ", ".join(_feature_text(f) for f in column.arguments)
        return f"{name_text(column.predicate)}({arguments})"
    return ", ".join(_feature_text(f) for f in column)


def _event_text(fact: kb.Event) -> str:
    from signlang.fmt import name_text

    if isinstance(fact, kb.Atom):
        return f"{name_text(fact.predicate)}({', '.join(name_text(a) for a in fact.arguments)})"
    return ", ".join(name_text(n) for n in sorted(fact))


def sign_text(world: kb.World, *, source: str = "") -> str:
    """The ``.sign`` text of a world read from PDDL (:func:`build_world`), canonical layout.

    Loading the text gives the same world: the same signs, significances, meanings, agent
    parameters, facts and goal.

    Examples
    --------
    >>> world = world_from_text(
    ...     "(define (domain d) (:predicates (p ?x)) (:action a :parameters (?x) :effect (p ?x)))",
    ...     "(define (problem q) (:domain d) (:objects o) (:goal (p o)))")
    >>> print(sign_text(world))
    sign object
    sign o : object
    sign p
    <BLANKLINE>
    sign a {
      significance (?x: object) {
        => p(?x)
      }
    }
    <BLANKLINE>
    agent planner {
      param search = "satisficing"
      param max_depth = 100000
      param max_expansions = 100000000
      meaning a { skill a }
    }
    <BLANKLINE>
    goal { p(o) }
    <BLANKLINE>
    """
    from signlang.fmt import fmt_text, name_text, value_text

    lines = [f"# {source}"] if source else []
    for sign in world.signs:
        head = f"sign {name_text(sign.name)}"
        if sign.isa:
            head += " : " + ", ".join(name_text(n) for n in sign.isa)
        if not sign.significance:
            lines.append(head)
            continue
        for significance in sign.significance:
            parameters = ", ".join(
                f"?{p.name}" + (f": {name_text(p.type)}" if p.type else "") for p in significance.parameters
            )
            matrix = significance.matrix
            conditions = [_column_text(c) for c in matrix.conditions]
            conditions += [f"not {_column_text(c)}" for c in matrix.absent]
            conditions += [
                f"{_feature_text(e.left)} {'!=' if e.negated else '='} {_feature_text(e.right)}"
                for e in matrix.equalities
            ]
            effects = [_column_text(c) for c in matrix.effects]
            effects += [f"not {_column_text(c)}" for c in matrix.deletes]
            lines.append(
                f"{head} {{ significance ({parameters}) {{ {' | '.join(conditions)} => {' | '.join(effects)} }} }}"
            )
    for spec in world.agents:
        lines.append(f"agent {name_text(spec.name)} {{")
        lines += [f"  param {name} = {value_text(value)}" for name, value in spec.parameters]
        for sign in world.signs:
            for meaning in sign.meanings_of(spec.name):
                assert meaning.operator is not None
                lines.append(
                    f"  meaning {name_text(meaning.action)} {{ "
                    f"{meaning.operator.kind} {name_text(meaning.operator.name)} }}"
                )
        lines.append("}")
    if world.facts:
        lines.append("fact { " + " | ".join(_event_text(e) for e in world.facts) + " }")
    if world.goal:
        lines.append("goal { " + " | ".join(_event_text(e) for e in world.goal) + " }")
    return fmt_text("\n".join(lines) + "\n")


__all__ = [
    "Action",
    "Domain",
    "Literal",
    "Problem",
    "build_world",
    "load_pddl",
    "read_domain",
    "read_problem",
    "sign_text",
    "world_from_text",
]
