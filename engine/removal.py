"""What removing an obstacle means in signs, read off the significances (never hard-coded).

An action removes an obstacle when one of its significances has the obstacle's variable in a
condition column that its effects do not restate and in an effect column of constant signs
(``destroy``: ``o p => o empty``): :func:`removal_for` finds it, :func:`gone_event` is the event
that says the obstacle is gone (``"obstacle 1", empty``), :func:`obstacle_facts` what an agent
learns of a recognised obstacle (the sign with its place), and :func:`destroyable_types` which
obstacle types the agent or a member it knows of may remove. The path feedback
(:mod:`engine.feedback`) turns blocking reports into beliefs and conditions with them.
"""

from __future__ import annotations

from dataclasses import dataclass

from grid import Workspace
from kb import KnowledgeBase, Significance, SignLink, Variable
from kb.graph import SignGraph
from kb.situations import Event


@dataclass(frozen=True)
class Removal:
    """How an action removes an obstacle: the significance and the "gone" event it produces.

    ``obstacle_var`` is the variable bound to the obstacle; ``gone`` the constant signs of the
    effect column that holds it (``("empty",)``); ``place_vars`` the other variables of the
    condition column that holds it (its place).
    """

    action: str
    obstacle_var: str
    gone: tuple[str, ...]
    place_vars: tuple[str, ...]


def _removal_of(significance: Significance, obstacle: str, graph: SignGraph, agent: str | None) -> Removal | None:
    typed = {p.name: p.type for p in significance.parameters}
    for var, type_name in typed.items():
        if type_name is not None and not graph.has_type(obstacle, type_name, agent=agent):
            continue
        target = Variable(var)
        for column in significance.matrix.effects:
            if target not in column:
                continue
            others = [f for f in column if f != target]
            if not others or not all(isinstance(f, SignLink) for f in others):
                continue
            before = [c for c in significance.matrix.conditions if target in c]
            if not before:
                continue
            # the obstacle's own fact must disappear: a column with the variable in the
            # conditions that is not restated in the effects
            if any(c in significance.matrix.effects for c in before):
                continue
            places = tuple(f.name for f in before[0] if isinstance(f, Variable) and f != target)
            return Removal(significance.action, var, tuple(sorted(f.name for f in others)), places)  # type: ignore[union-attr]
    return None


def removal_for(kb: KnowledgeBase, graph: SignGraph, obstacle: str) -> Removal | None:
    """The first significance (in sign order) that removes ``obstacle``, or None.

    Examples
    --------
    >>> from kb import CausalMatrix, Parameter, Sign, Significance
    >>> o, p = Variable("o"), Variable("p")
    >>> destroy = Sign("destroy", significance=(Significance("destroy",
    ...     (Parameter("o", "obstacle"), Parameter("p", "place")),
    ...     CausalMatrix(((o, p),), ((o, SignLink("empty")),), True)),))
    >>> kb = KnowledgeBase("A1", (Sign("obstacle"), Sign("place"), Sign("empty"), destroy,
    ...                           Sign("rock", isa=("obstacle",))), ())
    >>> removal_for(kb, SignGraph.of_kb(kb), "rock")
    Removal(action='destroy', obstacle_var='o', gone=('empty',), place_vars=('p',))
    """
    for sign in kb.signs:
        for significance in sign.significance:
            removal = _removal_of(significance, obstacle, graph, kb.agent)
            if removal is not None:
                return removal
    return None


def gone_event(removal: Removal, obstacle: str) -> Event:
    """``{"obstacle 1", "empty"}``: the event that says the obstacle is gone."""
    return frozenset((obstacle, *removal.gone))


def obstacle_facts(kb: KnowledgeBase, graph: SignGraph, removal: Removal, obstacle: str) -> frozenset[Event]:
    """What the agent now believes about a recognised obstacle: the sign with its place.

    The place comes from the obstacle sign's image: every image link whose sign has the type of
    the removal's place variable (``"obstacle 1"``: ``"place X6" | ot1`` gives
    ``{"obstacle 1", "place X6"}``).
    """
    significance = next(s for sign in kb.signs for s in sign.significance if s.action == removal.action)
    typed = {p.name: p.type for p in significance.parameters}
    links = [name for name in kb.sign(obstacle).image_links() if name in kb]
    facts = set()
    for var in removal.place_vars:
        type_name = typed.get(var)
        for name in links:
            if type_name is None or graph.has_type(name, type_name, agent=kb.agent):
                facts.add(frozenset((obstacle, name)))
                break
    if not removal.place_vars:
        facts.add(frozenset((obstacle,)))
    return frozenset(facts)


def destroyable_types(kb: KnowledgeBase, graph: SignGraph, workspace: Workspace) -> frozenset[str] | None:
    """Obstacle types the agent or a member it knows of can remove; None when unrestricted.

    From the where-constraints of the agent's own meanings and of the members' capabilities for
    every action that removes obstacles.
    """
    types = sorted({o.type for o in workspace.obstacles if o.type is not None})
    if not types:
        return frozenset()
    removers = set()
    for sign in kb.signs:
        for significance in sign.significance:
            for obstacle in workspace.obstacles:
                if obstacle.name is not None and obstacle.name in kb:
                    removal = _removal_of(significance, obstacle.name, graph, kb.agent)
                    if removal is not None:
                        removers.add((significance.action, removal.obstacle_var))
                        break
    allowed: set[str] = set()
    for action, var in sorted(removers):
        constraint_sets = [m.constraints for m in kb.own_meanings(action)]
        constraint_sets += [c.constraints for member in kb.members for c in member.capabilities if c.action == action]
        for constraints in constraint_sets:
            on_var = [c.type for c in constraints if c.variable == var]
            if not on_var:
                return None
            allowed.update(t for t in types if all(_type_matches(graph, kb, t, c) for c in on_var))
    return frozenset(allowed)


def _type_matches(graph: SignGraph, kb: KnowledgeBase, obstacle_type: str, constraint: str) -> bool:
    if obstacle_type == constraint:
        return True
    return obstacle_type in kb and graph.has_type(obstacle_type, constraint, agent=kb.agent)


__all__ = ["Removal", "destroyable_types", "gone_event", "obstacle_facts", "removal_for"]
