"""Warnings about traps: what the language allows but an author almost never means
(``docs/signlang.md``, *Warnings*): no goal, a skill named after nothing, a sign with an
obstacle's image that is no obstacle, an obstacle no removing action can ever match.
"""

from __future__ import annotations

import difflib

import kb
from kb.build import own_polygon
from signlang import ast
from signlang.check_base import CheckerBase, _q


class TrapChecks(CheckerBase):
    """The warnings of :class:`signlang.check.Analyzer`, given once the world is built."""

    def check_skill(self, filename: str, op: ast.SkillOp, action: str, agent: str) -> None:
        """A skill performs its meaning's action; one named after nothing is most likely a typo."""
        name = op.name.value
        if name == action or self.known(name, agent):
            return
        actions = [name for name, sign in self.sign_decls() if sign.significance] + [
            name
            for (_, name), node in self._specific_nodes.items()
            if any(isinstance(item, ast.SignificanceDecl) for item in node.items)
        ]
        close = difflib.get_close_matches(name, [action, *actions], n=1)
        hint = f" (did you mean {_q(close[0])}?)" if close else ""
        self.warn(
            filename,
            op.name,
            f"skill {_q(name)} names no action or sign of the world{hint}; the meaning of "
            f"{_q(action)} runs it as {_q(action)}'s significance says",
        )

    def check_traps(
        self, common: dict[str, kb.Sign], workspace: kb.WorkspaceSpec | None, *, has_goal: bool, first_file: str | None
    ) -> None:
        """Warnings: things the language allows that are almost never meant (docs/signlang.md);
        ``first_file``: the file of the first statement (None: there is none)."""
        if not has_goal and first_file is not None:
            self.warn(first_file, None, "the world has no goal: there is nothing to plan (add `goal { ... }`)")
        self.check_obstacle_like(common)
        # The names reaching the type sign are not asked again: their set goes before
        # check_removals makes the one of the places (in a large world, both are large).
        self._reaching_cache.pop(self.roles["type_sign"], None)
        if workspace is not None:
            self.check_removals(common, workspace)

    def _reaches(self, name: str, target: str, known: dict[str, bool]) -> bool:
        """Whether ``name``'s image links reach ``target`` in one step or more (``name in
        self.reaching(target)``), found by a walk along the links from ``name``; ``known`` keeps
        the answers for ``target`` found so far: the names on the way to it reach it, and every
        name of a walk that does not get there does not (the walk saw all it reaches)."""
        answer = known.get(name)
        if answer is not None:
            return answer
        seen = {name}
        stack = [(name, iter(self.image_links(name)))]
        while stack:
            for link in stack[-1][1]:
                if link == target or known.get(link) is True:
                    for on_the_way, _ in stack:
                        known[on_the_way] = True
                    return True
                if link not in seen and link not in known:  # a known False reaches nothing useful
                    seen.add(link)
                    stack.append((link, iter(self.image_links(link))))
                    break
            else:
                stack.pop()
        for name_seen in seen:
            known[name_seen] = False
        return False

    def _isa_reaches(self, name: str, target: str) -> bool:
        """``name : a``, ``a : b``, ... reaches ``target`` by ``:`` links alone (a type is a
        type by its declaration, not because an obstacle's image names one)."""
        seen, stack = set(), [name]
        while stack:
            current = stack.pop()
            if current == target:
                return True
            if current in seen:
                continue
            seen.add(current)
            found = self.sign_decl(current)
            if found is not None:
                stack.extend(found.isa)
        return False

    def check_obstacle_like(self, common: dict[str, kb.Sign]) -> None:
        """A sign whose image is an obstacle's (a polygon, or a place with one, and a type) but
        whose hierarchy does not reach the obstacle role: no obstacle is made of it, silently."""
        obstacle_sign, type_sign = self.roles["obstacle_sign"], self.roles["type_sign"]
        types = self.reaching(type_sign)
        obstacles = self.reaching(obstacle_sign)
        # Only a sign whose image names a type can have an obstacle's image: the table of links
        # says which (in a large world a few, or none, among the many places that name none).
        candidates = self.linking_to(types) - obstacles
        candidates.discard(obstacle_sign)
        if not candidates:
            return
        for name, sign in self.sign_decls():
            if name not in candidates:
                continue
            for image in sign.image:
                # "place" | type: set-style columns (an ordered event in an image is reported elsewhere)
                features = [f for column in image.conditions if isinstance(column, tuple) for f in column]
                kind = next(
                    (
                        f.name
                        for f in features
                        if isinstance(f, kb.SignLink) and f.name in types and self._isa_reaches(f.name, type_sign)
                    ),
                    None,
                )
                if kind is None:  # most signs (places, ...): no polygon to look for
                    continue
                where = any(
                    isinstance(f, kb.Polygon)
                    or (isinstance(f, kb.SignLink) and f.name in common and own_polygon(common[f.name]))
                    for f in features
                )
                if not where:
                    continue
                role = (
                    f"link it to {_q(obstacle_sign)} (`sign {_q(name)} : {obstacle_sign} {{ ... }}`)"
                    if obstacle_sign in self.common
                    else f"no sign {_q(obstacle_sign)} is declared: declare it, or name the obstacle "
                    f"role in the workspace (`obstacle_sign NAME`)"
                )
                declared = self.declared(self.common[name])
                self.warn(
                    declared.filename,
                    declared,
                    f"sign {_q(name)} has an obstacle's image (a place and the type {_q(kind)}) but is "
                    f"not an obstacle, so the workspace has no obstacle there: {role}",
                )
                break

    def check_removals(self, common: dict[str, kb.Sign], workspace: kb.WorkspaceSpec) -> None:
        """An obstacle that a removing significance (``?o, ?p => ?o, empty``) could take but can
        never match, because the obstacle's image names no sign for the place variable."""
        obstacle_sign = self.roles["obstacle_sign"]
        obstacle_types = self.reaching(obstacle_sign)  # and obstacle_sign itself
        removals = []  # (action, obstacle type, place variable types)
        for sign in common.values():
            for significance in sign.significance:
                removal = _removal_shape(significance, obstacle_sign, obstacle_types)
                if removal is not None:
                    removals.append((sign.name, *removal))
        if not removals:
            return
        # Whether an obstacle's links reach a place type is asked forwards, of those links only:
        # the names reaching a place type are most of a large world (a set of them all is its
        # check's largest table).
        reaches: dict[str, dict[str, bool]] = {}
        # the names of each obstacle kind of the removals: an obstacle fits one if it is one of them
        kinds = {kind: self.reaching(kind) for _, kind, _ in removals}
        for obstacle in workspace.obstacles:
            name = obstacle.name
            if name is None or obstacle.type is None or name not in common:
                continue
            fitting = [r for r in removals if name == r[1] or name in kinds[r[1]]]
            if not fitting:
                continue
            links = common[name].image_links()
            missing = []
            for action, _, place_types in fitting:
                lacking = [
                    t
                    for t in place_types
                    if t is not None and not self._links_reach(links, t, reaches.setdefault(t, {}))
                ]
                if not lacking:
                    break
                missing.append((action, lacking[0]))
            else:
                declared = self.declared(self.common[name])
                action, place_type = missing[0]
                self.warn(
                    declared.filename,
                    declared,
                    f"obstacle {_q(name)} can never be removed: {_q(action)} needs its "
                    f'{_q(place_type)}, but its image names none (write it as `{{ "PLACE" | TYPE }}`)',
                )

    def _links_reach(self, links: tuple[str, ...], target: str, known: dict[str, bool]) -> bool:
        """Whether one of ``links`` is ``target`` or reaches it (:meth:`_reaches`, whose answers
        ``known`` keeps: most links of a large world's obstacles are asked again and again)."""
        for link in links:
            if link == target:
                return True
            answer = known.get(link)
            if answer is None:
                if target in self.image_links(link):  # one step (an obstacle's place): no walk
                    known[link] = answer = True
                else:
                    answer = self._reaches(link, target, known)
            if answer:
                return True
        return False


def _removal_shape(
    significance: kb.Significance, obstacle_sign: str, obstacle_types: set[str] | frozenset[str]
) -> tuple[str, tuple[str | None, ...]] | None:
    """(obstacle variable type, place variable types) when the significance removes what one of
    its obstacle-typed variables (typed ``obstacle_sign`` or one of ``obstacle_types``) names: a condition column with the variable that the effects
    drop, and an effect column with the variable and constant signs only (``?o, empty``); else
    None. Mirrors how the engine finds removals (engine.pathops)."""
    typed = {p.name: p.type for p in significance.parameters}
    matrix = significance.matrix
    for name, kind in typed.items():
        if kind is None or (kind != obstacle_sign and kind not in obstacle_types):
            continue
        target = kb.Variable(name)
        after = [c for c in matrix.effects if target in c]
        if not any(len(c) > 1 and all(isinstance(f, kb.SignLink) for f in c if f != target) for c in after):
            continue
        before = [c for c in matrix.conditions if target in c]
        if not before or any(c in matrix.effects for c in before):
            continue
        places = tuple(typed.get(f.name) for f in before[0] if isinstance(f, kb.Variable) and f != target)
        return kind, places
    return None
