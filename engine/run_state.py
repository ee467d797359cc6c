"""What the parts of one coalition run share: the state the path feedback, the message protocol and
the common-plan assembly read and update.

:class:`engine.coalition._Run` sets every attribute and inherits the parts
(:class:`engine.feedback.PathFeedback`, :class:`engine.messages.MessageProtocol`); this base
names, with their types, the attributes and the few methods one part calls on another, so that
each part can be read (and type-checked) on its own.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from engine.members import Member, MessageState, Request
from engine.pathops import PathOperators, Target
from engine.trace import Trace
from grid import Workspace
from kb import Circle, Point, Polygon, World
from kb.situations import Event

ActionKey = tuple[str, tuple[tuple[str, str], ...]]


class RunState:
    """The shared state of a coalition run (see the module docstring)."""

    world: World
    trace: Trace
    workspace: Workspace
    ops: PathOperators
    names: frozenset[str]
    order: dict[str, int]
    agents: dict[str, Member]
    messages: list[MessageState]
    queue: list[MessageState]
    observed: frozenset[Event]
    pma_calls: int
    pma_expansions: int
    rounds: int
    # obstacle types each member (or one it knows of) can remove; None: unrestricted
    destroyable: dict[str, frozenset[str] | None]
    # memos of the path feedback, per run
    _targets: dict[tuple[str, object], Target]
    _under: dict[Polygon, frozenset[int]]
    _recognised: dict[tuple[str, int], str | None]
    _pocketed: set[tuple[str, str, tuple[tuple[str, str], ...]]]
    _regions: dict[str, dict[str, frozenset[int]]]
    _opens: dict[tuple[object, ...], bool]
    _reused: set[tuple[str, ActionKey]]
    _relaxed: set[tuple[str, ActionKey, frozenset[Event]]]

    # -- what one part asks of another (the run, or the other part, defines them) -------------
    # declared as callables, not as methods with a body: a part calls them, never defines them
    plan_agent: Callable[[Member, int | None], bool]  # the coalition's PMA + S-step loop
    _gone: Callable[[Member, Iterable[Event]], set[str]]  # obstacles that events say are removed
    _place_target: Callable[[str, Point | Circle | Polygon], Target]  # the path feedback's
    message_for: Callable[[Request], MessageState]  # the message protocol's
