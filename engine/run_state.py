"""What the parts of one coalition run share: the state the path feedback, the message protocol and
the common-plan assembly read and update.

:class:`engine.coalition._Run` sets every attribute and inherits the parts
(:class:`engine.feedback.PathFeedback`, :class:`engine.messages.MessageProtocol`); this base
names, with their types, the attributes and the few methods one part calls on another, so that
each part can be read (and type-checked) on its own.
"""

from __future__ import annotations

from collections.abc import Iterable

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

    # -- what one part asks of another ----------------------------------------------------

    def plan_agent(self, agent: Member, parent: int | None) -> bool:
        """Plan ``agent`` (the coalition's PMA + S-step loop)."""
        raise NotImplementedError

    def _gone(self, agent: Member, events: Iterable[Event]) -> set[str]:
        """The obstacles that ``events`` say are removed."""
        raise NotImplementedError

    def _place_target(self, name: str, geometry: Point | Circle | Polygon) -> Target:
        """Where a move to the place ``name`` aims (the path feedback's)."""
        raise NotImplementedError

    def message_for(self, request: Request) -> MessageState:
        """The message that carries ``request`` (the message protocol's)."""
        raise NotImplementedError
