"""The sign world model as a networkx hypergraph, and the queries the engine asks of it.

A causal matrix links a sign to *sets* of signs (its columns), so the sign world is a hypergraph.
It is stored bipartite-encoded in a :class:`networkx.DiGraph`:

========================  =====================================================================
node                      attributes
========================  =====================================================================
``("sign", name)``        ``kind="sign"``, ``name``, ``scope`` (None: common, else the agent
                          whose specific sign it is), ``defined`` (False for a linked name that
                          has no sign), ``sign`` (the :class:`~kb.model.Sign`)
``("sign", name, a)``     an agent ``a``'s specific sign in a graph of a whole world, so that
                          two agents' ``"obstacle 1"`` do not clash
``("matrix", id)``        ``kind="matrix"``, ``owner`` (sign name), ``scope``, ``component``
                          (``"image"`` | ``"significance"`` | ``"meaning"``), ``index`` (in that
                          component), ``agent`` (meanings only, else None), ``procedural``,
                          ``action`` (significances and meanings), ``significance`` /
                          ``meaning`` (the model object)
``("column", id)``        ``kind="column"``, ``matrix`` (id), ``index``, ``role``
                          (``"condition"`` | ``"effect"``), ``features`` (the whole column),
                          ``literals`` (its literal and geometry features), ``variables``
========================  =====================================================================

Edges carry ``kind``: ``"component"`` sign -> matrix, ``"column"`` matrix -> column, ``"link"``
column -> sign (one per linked sign), ``"isa"`` sign -> sign, ``"step"`` meaning matrix -> the
sign of a sub-action (``positions``: where it occurs in the decomposition) and ``"type"`` matrix
-> the sign a parameter or ``where`` clause names as a type (``variables``).

Queries resolve sign names in a *view*; a name that is no sign of the view is a leaf (no links,
no ancestors, no meanings). Views: in a graph of one knowledge base (:meth:`SignGraph.of_kb`,
what the engine uses) that is the agent's knowledge; in a graph of a whole world
(:meth:`SignGraph.of_world`) the common signs, or with ``agent=`` one agent's view (its specific
signs override common ones, exactly as :meth:`kb.model.World.knowledge_base`).

Why one module of this size: the sign graph and its queries are one class over one networkx
graph (the table above is its schema); the action hierarchy is :mod:`kb.hierarchy`'s.

Examples
--------
>>> from kb.model import CausalMatrix, KnowledgeBase, Sign, SignLink
>>> door = Sign("obstacle 1", isa=("obstacle",),
...             image=(CausalMatrix(((SignLink("place X6"),), (SignLink("ot1"),))),))
>>> signs = (Sign("obstacle"), Sign("obstacle_type"), Sign("ot1", isa=("obstacle_type",)),
...          Sign("place X6"), door)
>>> graph = SignGraph.of_kb(KnowledgeBase("A1", signs, ()))
>>> sorted(graph.image_ancestors("obstacle 1"))
['obstacle', 'obstacle_type', 'ot1', 'place X6']
>>> graph.instances_of("obstacle_type")
('obstacle 1', 'ot1')
>>> graph.mentioned_by("ot1")
(('obstacle 1', 0, 1),)
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any

from kb.hierarchy import action_tree, operator_label
from kb.model import (
    GEOMETRY_TYPES,
    AgentSpec,
    CausalMatrix,
    KnowledgeBase,
    Literal,
    Meaning,
    Sign,
    SignLink,
    Variable,
    World,
)

if TYPE_CHECKING:  # networkx takes a while to import: only the encoding (SignGraph.graph) needs it
    import networkx as nx

Node = tuple[Any, ...]
"""A graph node: ``("sign", name)``, ``("sign", name, agent)``, ``("matrix", id)``, ``("column", id)``."""

_View = dict[str, Node]


class SignGraph:
    """The bipartite-encoded hypergraph of a :class:`~kb.model.World` or a knowledge base.

    Build it with :meth:`of_kb` or :meth:`of_world`; it is immutable afterwards. Closures
    (ancestors, instances) are computed on first use and cached on the instance, so repeated
    queries cost O(answer).

    Attributes
    ----------
    graph : networkx.DiGraph
        The encoding described in the module documentation, built on first access (the queries
        use their own indexes, so planners that never look at it do not pay for it). Treat it
        as read-only.

    Examples
    --------
    >>> from kb.model import KnowledgeBase, Sign
    >>> graph = SignGraph.of_kb(KnowledgeBase("A1", (Sign("agent"), Sign("A2", isa=("agent",))), ()))
    >>> graph.has_type("A2", "agent"), graph.has_type("agent", "A2")
    (True, False)
    """

    __slots__ = (
        "_ancestors",
        "_down",
        "_graph",
        "_instances",
        "_meanings",
        "_members",
        "_mentions",
        "_owner",
        "_scopes",
        "_signs",
        "_up",
        "_views",
    )

    def __init__(
        self,
        scopes: Sequence[tuple[str | None, Sequence[Sign]]],
        members: Sequence[AgentSpec],
        view_agents: Iterable[str],
        owner: str | None,
    ) -> None:
        # Private: use of_kb / of_world. ``scopes`` pairs a scope (None: common) with its signs;
        # ``owner`` is the knowledge base's agent (None for a world graph).
        self._owner = owner
        self._members = tuple(members)
        self._ancestors: dict[tuple[str | None, Node], frozenset[str]] = {}
        self._instances: dict[tuple[str | None, str], tuple[str, ...]] = {}
        self._meanings: dict[str | None, dict[tuple[str, str], tuple[Meaning, ...]]] = {}
        self._up: dict[Node, tuple[str, ...]] = {}
        self._down: dict[str, list[Node]] = {}
        self._mentions: dict[str, list[tuple[Node, int, int]]] = {}

        # The last sign of a name wins, as in KnowledgeBase and World lookups.
        self._scopes = tuple((scope, tuple({s.name: s for s in signs}.values())) for scope, signs in scopes)
        self._signs: dict[Node, Sign] = {}
        common: _View = {}
        specific: dict[str, _View] = {}
        for scope, signs in self._scopes:
            target = common if scope is None else specific.setdefault(scope, {})
            for sign in signs:
                node = ("sign", sign.name) if scope is None else ("sign", sign.name, scope)
                target[sign.name] = node
                self._signs[node] = sign
                self._index_image(node, sign)
        # A view maps a name to its node and carries the key its cached closures are stored
        # under; agents without specific signs share the common view and its caches.
        self._views: dict[str | None, tuple[str | None, _View]] = {None: (None, common)}
        for agent in (*view_agents, *specific):
            if agent in specific:
                self._views[agent] = (agent, {**common, **specific[agent]})
            else:
                self._views[agent] = (None, common)
        self._graph: nx.DiGraph[Node] | None = None

    def _index_image(self, node: Node, sign: Sign) -> None:
        # The image hierarchy is indexed by name, not node, so that each view resolves the
        # names itself (an agent's specific sign may stand in for a common one).
        links = sign.image_links()
        self._up[node] = links
        for name in links:
            self._down.setdefault(name, []).append(node)
        for index, matrix in enumerate(sign.image):
            for column_index, column in enumerate(matrix.columns):
                for name in dict.fromkeys(f.name for f in column if isinstance(f, SignLink)):
                    self._mentions.setdefault(name, []).append((node, index, column_index))

    @property
    def graph(self) -> nx.DiGraph[Node]:
        """The bipartite networkx encoding (built on first use: the queries do not need it)."""
        if self._graph is None:
            self._graph = self._build()
        return self._graph

    # ---- construction -----------------------------------------------------------------------

    @classmethod
    def of_kb(cls, kb: KnowledgeBase) -> SignGraph:
        """The graph of one agent's knowledge base: what that agent's planner reasons over.

        Parameters
        ----------
        kb : KnowledgeBase
            Common signs merged with the agent's specific ones, and the other members.

        Returns
        -------
        SignGraph
            Sign nodes are ``("sign", name)``; queries about ``agent`` accept ``kb.agent`` only.

        Examples
        --------
        >>> from kb.model import KnowledgeBase, Sign
        >>> SignGraph.of_kb(KnowledgeBase("A1", (Sign("place"),), ())).graph.nodes[("sign", "place")]["kind"]
        'sign'
        """
        return cls([(None, kb.signs)], kb.members, (kb.agent,), kb.agent)

    @classmethod
    def of_world(cls, world: World) -> SignGraph:
        """The graph of a whole world: common signs plus every agent's specific signs.

        Parameters
        ----------
        world : World
            The model; an agent's specific signs become ``("sign", name, agent)`` nodes.

        Returns
        -------
        SignGraph
            Queries use the common signs, or one agent's view with ``agent=``.

        Examples
        --------
        >>> from kb.model import AgentSpec, Sign, World
        >>> world = World(signs=(Sign("agent"), Sign("A1", isa=("agent",))),
        ...               agents=(AgentSpec("A1", "place X4", (5.0, 8.0)),),
        ...               specific=(("A1", (Sign("I", isa=("A1",)),)),))
        >>> graph = SignGraph.of_world(world)
        >>> ("sign", "I", "A1") in graph.graph
        True
        >>> graph.has_type("I", "agent", agent="A1")
        True
        """
        scopes: list[tuple[str | None, Sequence[Sign]]] = [(None, world.signs)]
        scopes.extend((agent, signs) for agent, signs in world.specific)
        return cls(scopes, world.agents, world.agent_names, None)

    def _build(self) -> nx.DiGraph[Node]:
        nodes: dict[Node, dict[str, Any]] = {}
        edges: list[tuple[Node, Node, dict[str, Any]]] = []
        matrix_ids = itertools.count()
        column_ids = itertools.count()
        for scope, signs in self._scopes:
            view = self._views[scope][1]

            def resolve(name: str) -> Node:
                node = view.get(name)
                if node is None:
                    node = ("sign", name)
                    nodes.setdefault(
                        node, {"kind": "sign", "name": name, "scope": None, "defined": False, "sign": None}
                    )
                return node

            def add_matrix(owner: Node, sign: Sign, matrix: CausalMatrix | None, attributes: dict[str, Any]) -> Node:
                matrix_node: Node = ("matrix", next(matrix_ids))
                nodes[matrix_node] = {
                    "kind": "matrix",
                    "owner": sign.name,
                    "scope": scope,
                    "procedural": matrix.procedural if matrix else False,
                    "agent": None,
                    **attributes,
                }
                edges.append((owner, matrix_node, {"kind": "component", "component": attributes["component"]}))
                if matrix is None:
                    return matrix_node
                conditions = len(matrix.conditions)
                for index, column in enumerate(matrix.columns):
                    column_node: Node = ("column", next(column_ids))
                    nodes[column_node] = {
                        "kind": "column",
                        "matrix": matrix_node[1],
                        "index": index,
                        "role": "condition" if index < conditions else "effect",
                        "features": column,
                        "literals": tuple(f for f in column if isinstance(f, (Literal, *GEOMETRY_TYPES))),
                        "variables": tuple(f.name for f in column if isinstance(f, Variable)),
                    }
                    edges.append((matrix_node, column_node, {"kind": "column"}))
                    for name in dict.fromkeys(f.name for f in column if isinstance(f, SignLink)):
                        edges.append((column_node, resolve(name), {"kind": "link"}))
                return matrix_node

            def add_types(matrix_node: Node, typed: Iterable[tuple[str, str | None]]) -> None:
                variables: dict[str, list[str]] = {}
                for variable, type_name in typed:
                    if type_name is not None:
                        variables.setdefault(type_name, []).append(variable)
                for type_name, names in variables.items():
                    edges.append((matrix_node, resolve(type_name), {"kind": "type", "variables": tuple(names)}))

            for sign in signs:
                node = view[sign.name]
                nodes[node] = {"kind": "sign", "name": sign.name, "scope": scope, "defined": True, "sign": sign}
                for name in dict.fromkeys(sign.isa):
                    edges.append((node, resolve(name), {"kind": "isa"}))
                for index, matrix in enumerate(sign.image):
                    add_matrix(node, sign, matrix, {"component": "image", "index": index})
                for index, significance in enumerate(sign.significance):
                    matrix_node = add_matrix(
                        node,
                        sign,
                        significance.matrix,
                        {
                            "component": "significance",
                            "index": index,
                            "action": significance.action,
                            "significance": significance,
                        },
                    )
                    add_types(matrix_node, ((p.name, p.type) for p in significance.parameters))
                for index, meaning in enumerate(sign.meanings):
                    matrix_node = add_matrix(
                        node,
                        sign,
                        meaning.matrix,
                        {
                            "component": "meaning",
                            "index": index,
                            "agent": meaning.agent,
                            "action": meaning.action,
                            "meaning": meaning,
                        },
                    )
                    add_types(
                        matrix_node,
                        [
                            *((p.name, p.type) for p in meaning.parameters),
                            *((c.variable, c.type) for c in meaning.constraints),
                        ],
                    )
                    positions: dict[str, list[int]] = {}
                    for position, call in enumerate(meaning.steps):
                        positions.setdefault(call.action, []).append(position)
                    for action, where in positions.items():
                        edges.append((matrix_node, resolve(action), {"kind": "step", "positions": tuple(where)}))
        import networkx as nx

        graph: nx.DiGraph[Node] = nx.DiGraph()
        graph.add_nodes_from(nodes.items())
        graph.add_edges_from(edges)
        return graph

    # ---- views --------------------------------------------------------------------------------

    def _view(self, agent: str | None) -> tuple[str | None, _View]:
        try:
            return self._views[agent]
        except KeyError:
            known = ", ".join(sorted(a for a in self._views if a is not None)) or "none"
            whose = f"{self._owner}'s knowledge base" if self._owner else "this world"
            raise KeyError(f"{whose} has no view of agent {agent!r} (agents: {known})") from None

    # ---- image hierarchy ----------------------------------------------------------------------

    def image_ancestors(self, name: str, *, agent: str | None = None) -> frozenset[str]:
        """Every sign name reachable from ``name`` through image links (``isa`` and image features).

        Parameters
        ----------
        name : str
            A sign of the view.
        agent : str, optional
            Whose view (world graphs); None is the common signs (or the knowledge base's agent).

        Returns
        -------
        frozenset of str
            The proper ancestors (never ``name`` itself, even on a cycle of image links); empty
            for a name that is no sign of the view.

        Raises
        ------
        KeyError
            The graph has no view of ``agent``.

        Examples
        --------
        >>> from kb.model import KnowledgeBase, Sign
        >>> kb = KnowledgeBase("A1", (Sign("obstacle"), Sign("o1", isa=("obstacle",))), ())
        >>> SignGraph.of_kb(kb).image_ancestors("o1")
        frozenset({'obstacle'})
        """
        key, view = self._view(agent)
        node = view.get(name)
        if node is None:
            return frozenset()
        cached = self._ancestors.get((key, node))
        if cached is not None:
            return cached
        seen: set[str] = set()
        stack = [node]
        while stack:
            for link in self._up.get(stack.pop(), ()):
                if link in seen:
                    continue
                seen.add(link)
                target = view.get(link)
                if target is None:
                    continue
                known = self._ancestors.get((key, target))
                if known is not None:
                    # A cached closure is complete, so there is nothing left to expand below it.
                    seen.update(known)
                else:
                    stack.append(target)
        seen.discard(name)
        result = frozenset(seen)
        self._ancestors[(key, node)] = result
        return result

    def has_type(self, name: str, type_name: str, *, agent: str | None = None) -> bool:
        """Whether sign ``name`` has type ``type_name``: the same sign, or an image ancestor.

        Parameters
        ----------
        name : str
            A sign of the view.
        type_name : str
            The type, e.g. ``"obstacle"`` or ``"ot1"``.
        agent : str, optional
            Whose view (world graphs).

        Returns
        -------
        bool

        Examples
        --------
        >>> from kb.model import KnowledgeBase, Sign
        >>> graph = SignGraph.of_kb(KnowledgeBase("A1", (Sign("place"), Sign("X1", isa=("place",))), ()))
        >>> graph.has_type("X1", "place"), graph.has_type("X1", "X1"), graph.has_type("place", "X1")
        (True, True, False)
        """
        return name == type_name or type_name in self.image_ancestors(name, agent=agent)

    def instances_of(self, type_name: str, *, agent: str | None = None) -> tuple[str, ...]:
        """The signs of the view whose image ancestors include ``type_name``, sorted by name.

        Parameters
        ----------
        type_name : str
            A sign of the view.
        agent : str, optional
            Whose view (world graphs).

        Returns
        -------
        tuple of str
            Candidates for a variable of that type, never ``type_name`` itself. Note that an
            agent's ``I`` sign (``isa`` the agent) is an instance of ``agent``, and that an image
            feature is an image link: ``"obstacle 1"`` (image ``"place X6" | ot1``) is an
            instance of ``place`` too.

        Examples
        --------
        >>> from kb.model import KnowledgeBase, Sign
        >>> signs = (Sign("place"), Sign("X4", isa=("place",)), Sign("X1", isa=("place",)))
        >>> SignGraph.of_kb(KnowledgeBase("A1", signs, ())).instances_of("place")
        ('X1', 'X4')
        """
        key, view = self._view(agent)
        cached = self._instances.get((key, type_name))
        if cached is not None:
            return cached
        found: set[str] = set()
        stack = [type_name]
        while stack:
            for node in self._down.get(stack.pop(), ()):
                name = node[1]
                if view.get(name) == node and name not in found:
                    found.add(name)
                    stack.append(name)
        found.discard(type_name)
        result = tuple(sorted(found))
        self._instances[(key, type_name)] = result
        return result

    def mentioned_by(self, name: str, *, agent: str | None = None) -> tuple[tuple[str, int, int], ...]:
        """The image columns that link to ``name``: the up-links of activation spreading.

        Parameters
        ----------
        name : str
            A sign of the view.
        agent : str, optional
            Whose view (world graphs).

        Returns
        -------
        tuple of (sign, image matrix index, column index)
            Sorted; the indices are into ``Sign.image`` and ``CausalMatrix.columns``.

        Examples
        --------
        >>> from kb.model import CausalMatrix, KnowledgeBase, Sign, SignLink
        >>> o1 = Sign("o1", image=(CausalMatrix(((SignLink("X6"),), (SignLink("ot1"),))),))
        >>> SignGraph.of_kb(KnowledgeBase("A1", (Sign("X6"), Sign("ot1"), o1), ())).mentioned_by("X6")
        (('o1', 0, 0),)
        """
        _, view = self._view(agent)
        return tuple(
            sorted(
                (node[1], matrix, column)
                for node, matrix, column in self._mentions.get(name, ())
                if view.get(node[1]) == node
            )
        )

    # ---- action hierarchy ---------------------------------------------------------------------

    def meanings_of(self, agent: str, action: str) -> tuple[Meaning, ...]:
        """The personal meanings ``agent`` has for ``action`` in its view, in declaration order.

        Parameters
        ----------
        agent : str
            The agent (a knowledge-base graph answers for its own agent only).
        action : str
            The action sign, e.g. ``"move"``.

        Returns
        -------
        tuple of Meaning
            Empty when the agent cannot perform the action itself.

        Examples
        --------
        >>> from kb.model import KnowledgeBase, Meaning, Operator, Sign
        >>> move = Sign("move", meanings=(Meaning("A1", "move", operator=Operator("path", "theta")),))
        >>> [m.operator.name for m in SignGraph.of_kb(KnowledgeBase("A1", (move,), ())).meanings_of("A1", "move")]
        ['theta']
        """
        return self._meaning_index(agent).get((agent, action), ())

    def _meaning_index(self, agent: str) -> dict[tuple[str, str], tuple[Meaning, ...]]:
        key, view = self._view(agent)
        index = self._meanings.get(key)
        if index is None:
            collected: dict[tuple[str, str], list[Meaning]] = {}
            for node in view.values():
                for meaning in self._signs[node].meanings:
                    collected.setdefault((meaning.agent, meaning.action), []).append(meaning)
            index = {k: tuple(v) for k, v in collected.items()}
            self._meanings[key] = index
        return index

    def performable(self, agent: str) -> frozenset[str]:
        """The actions ``agent`` has personal meanings for: what it can do itself.

        Parameters
        ----------
        agent : str
            The agent.

        Returns
        -------
        frozenset of str

        Examples
        --------
        >>> from kb.model import KnowledgeBase, Meaning, Operator, Sign
        >>> move = Sign("move", meanings=(Meaning("A1", "move", operator=Operator("path", "theta")),))
        >>> SignGraph.of_kb(KnowledgeBase("A1", (move, Sign("destroy")), ())).performable("A1")
        frozenset({'move'})
        """
        return frozenset(action for who, action in self._meaning_index(agent) if who == agent)

    def askable(self, agent: str) -> dict[str, tuple[str, ...]]:
        """For each action another coalition member can do, the members ``agent`` may ask.

        Parameters
        ----------
        agent : str
            The asking agent.

        Returns
        -------
        dict of str to tuple of str
            Action -> helper names in declaration order; keys sorted. Actions in this dict but not
            in :meth:`performable` are the ones ``agent`` can get done only by asking.

        Examples
        --------
        >>> from kb.model import AgentSpec, Capability, KnowledgeBase, Sign
        >>> a2 = AgentSpec("A2", "X5", (5.0, 32.0), capabilities=(Capability("destroy"),))
        >>> SignGraph.of_kb(KnowledgeBase("A1", (Sign("destroy"),), (a2,))).askable("A1")
        {'destroy': ('A2',)}
        """
        self._view(agent)
        helpers: dict[str, list[str]] = {}
        for member in self._members:
            if member.name == agent:
                continue
            for capability in member.capabilities:
                names = helpers.setdefault(capability.action, [])
                if member.name not in names:
                    names.append(member.name)
        return {action: tuple(helpers[action]) for action in sorted(helpers)}

    def action_hierarchy(self, agent: str, action: str) -> nx.DiGraph[Node]:
        """The action hierarchy below ``action`` for ``agent``: meanings, sub-actions, operators.

        Parameters
        ----------
        agent : str
            Whose personal meanings are followed (sub-actions through the same agent's meanings).
        action : str
            The top action sign.

        Returns
        -------
        networkx.DiGraph
            Nodes ``("action", name)`` (``own``: whether the agent has a meaning for it),
            ``("meaning", action, i)`` (``meaning``, the i-th of the agent's meanings for the
            action), ``("operator", action, i)`` (``operator``, ``label``). Edges: action ->
            meaning, meaning -> operator, meaning -> sub-action (``positions`` in the
            decomposition, ``calls``: the :class:`~kb.model.ActionCall` objects). The root is
            ``graph.graph["root"]``.

        Raises
        ------
        ValueError
            The decompositions are cyclic; the message names the cycle.
        KeyError
            The graph has no view of ``agent``.

        Examples
        --------
        >>> from kb.model import ActionCall, KnowledgeBase, Meaning, Operator, Sign
        >>> move1 = Sign("move 1", meanings=(Meaning("A1", "move 1",
        ...              steps=(ActionCall("move 3"), ActionCall("move 3"))),))
        >>> move3 = Sign("move 3", meanings=(Meaning("A1", "move 3", operator=Operator("path", "lian")),))
        >>> tree = SignGraph.of_kb(KnowledgeBase("A1", (move1, move3), ())).action_hierarchy("A1", "move 1")
        >>> tree.edges[("meaning", "move 1", 0), ("action", "move 3")]["positions"]
        (0, 1)
        >>> [tree.nodes[n]["label"] for n in tree if n[0] == "operator"]
        ['path lian']
        """
        _, view = self._view(agent)
        meanings = self._meaning_index(agent)
        return action_tree(agent, action, lambda name: meanings.get((agent, name), ()), view.__contains__)


__all__ = ["Node", "SignGraph", "operator_label"]
