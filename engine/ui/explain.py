"""Why is a step in the common plan? Plain sentences from the result's own data.

An explanation names the goal events the step serves, the regressions of the PMA search that chose
it (from the trace), and the failure or message that caused it: for a step that answers a message,
the sender's reason and where the blocking obstacle was recognised.

Examples
--------
>>> from engine.result import CoalitionResult, PlanStep
>>> from engine.trace import Trace
>>> from kb import World
>>> from engine.dependency_graph import DependencyGraph
>>> step = PlanStep("A1.1", "A1", "move", (("a", "A1"), ("from", "place X4"), ("to", "place X1")),
...                 "move", "path theta", serves=(frozenset({"A1", "place X1"}),))
>>> result = CoalitionResult(True, "", {"A1": (step,)}, (), (), DependencyGraph(), Trace(), None, World(()))
>>> print(explain_step(result, "A1.1").splitlines()[0])
A1.1: A1 moves from place X4 to place X1 (path theta).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence

from engine.result import CoalitionResult, Message, PlanStep
from engine.trace import Trace, TraceRecord
from engine.ui.text import binding_pairs, cells_by_obstacle, format_cells, measure

# Variables whose name reads as a preposition in a sentence ("moves from X to Y", "destroys O at P").
PREPOSITIONS = {"from": "from", "to": "to", "via": "via", "at": "at", "p": "at", "place": "at"}

_WORD = re.compile(r"[a-z]+\Z")


class UnknownStep(KeyError):
    """The step id names no step and no message; the message lists the valid ids."""

    def __str__(self) -> str:
        return str(self.args[0])


def _third_person(verb: str) -> str:
    if verb.endswith(("s", "sh", "ch", "x", "z", "o")):
        return verb + "es"
    if verb.endswith("y") and len(verb) > 1 and verb[-2] not in "aeiou":
        return verb[:-1] + "ies"
    return verb + "s"


_QUOTED = re.compile(r'"((?:[^"\\]|\\.)*)"')


def plain(text: str) -> str:
    """Text for a sentence: sign names without their ``.sign`` quotes, no final full stop.

    Examples
    --------
    >>> plain('the path to "place X1" is blocked by "obstacle 1".')
    'the path to place X1 is blocked by obstacle 1'
    """
    return _QUOTED.sub(lambda m: m.group(1), text).strip().rstrip(".")


def _reading_order(name: str) -> tuple[bool, str]:
    # Subjects ("A1", "obstacle 1", "place X1") before bare state words ("empty"), so an event
    # reads "obstacle 1, empty".
    return (name.isalpha() and name.islower(), name)


def _event_text(fact: Iterable[str]) -> str:
    return ", ".join(sorted(fact, key=_reading_order))


def _events_text(facts: Iterable[Iterable[str]]) -> str:
    return "; ".join(_event_text(fact) for fact in facts)


def describe_action(agent: str, action: str, args: Sequence[tuple[str, str]], *, infinitive: bool = False) -> str:
    """``A1 moves from place X4 to place X1`` for an actor and a bound action.

    With ``infinitive`` the actor is left out and the verb is not conjugated (``destroy
    obstacle 1 at place X6``), for "asks A2 to ...".

    Examples
    --------
    >>> describe_action("A2", "destroy", [("a", "A2"), ("o", "obstacle 1"), ("p", "place X6")])
    'A2 destroys obstacle 1 at place X6'
    >>> describe_action("A2", "destroy", [("a", "A2"), ("o", "obstacle 1")], infinitive=True)
    'destroy obstacle 1'
    """
    pairs = list(args)
    for index, (_, value) in enumerate(pairs):
        if value == agent:
            del pairs[index]
            break
    words = [PREPOSITIONS[var] + " " + value if var in PREPOSITIONS else value for var, value in pairs]
    if _WORD.match(action):
        verb = [action] if infinitive else [agent, _third_person(action)]
    else:
        verb = ["perform" if infinitive else f"{agent} performs", f'"{action}"']
    return " ".join([*verb, *words])


def valid_ids(result: CoalitionResult) -> list[str]:
    """Every id :func:`explain_step` accepts: step ids in plan order, then ``m<id>`` messages."""
    return [step.id for step in result.all_steps()] + [f"m{m.id}" for m in result.messages]


def _message_id(step_id: str) -> int | None:
    match = re.fullmatch(r"(?:m|message\s*)(\d+)", step_id.strip(), flags=re.IGNORECASE)
    return int(match.group(1)) if match else None


def _obstacles_in(result: CoalitionResult, *bindings: Sequence[tuple[str, str]]) -> list[str]:
    """The workspace obstacles (by sign name) that the given bindings are about, in order."""
    spec = result.world.workspace
    known = {o.name for o in spec.obstacles if o.name is not None} if spec is not None else set()
    return list(dict.fromkeys(value for args in bindings for _, value in args if value in known))


def _recognised_from(trace: Trace, obstacle: str, agent: str | None) -> str:
    """``recognised from cells (16,5)–(16,10)`` from the operator call that hit the obstacle."""
    for record in trace.of_kind("operator"):
        if agent is not None and record.agent not in (agent, None):
            continue
        blocking = [str(b) for b in record.data.get("blocking") or ()]
        if obstacle not in blocking:
            continue
        cells = cells_by_obstacle(blocking, record.data.get("cells")).get(obstacle)
        if cells:
            return f"recognised from cells {format_cells(cells)}"
    for record in trace.of_kind("recognition"):
        if agent is not None and record.agent not in (agent, None):
            continue
        actualised = {str(a.get("sign")): a.get("value") for a in record.data.get("actualised") or ()}
        if obstacle in actualised:
            features = [str(f) for f in record.data.get("features") or ()]
            shown = ", ".join(features[:3]) + (", …" if len(features) > 3 else "")
            value = actualised[obstacle]
            strength = f" (activation {measure(value, 'activation')})" if isinstance(value, (int, float)) else ""
            return f"recognised from {shown or 'its features'}{strength}"
    return ""


def _regressions(trace: Trace, trace_id: int | None) -> str:
    """The PMA decisions above a trace record: which iteration, through which regressions."""
    if trace_id is None or not 0 <= trace_id < len(trace):
        return ""
    chain: list[TraceRecord] = [trace[trace_id], *trace.ancestors(trace_id)]
    chain.reverse()  # root first
    where: list[str] = []
    steps: list[str] = []
    for record in chain:
        data = record.data
        if record.kind == "round" and "number" in data:
            where.append(f"round {data['number']}")
        elif record.kind == "pma" and "iteration" in data:
            where.append(f"iteration {data['iteration']}")
        elif record.kind == "p_step" and "action" in data:
            call = f"{data['action']}({', '.join(v for _, v in binding_pairs(data.get('args', ())))})"
            goal = data.get("goal")
            steps.append(call + (f" (goal then: {_events_text(goal)})" if goal else ""))
    owner = next((r.agent for r in reversed(chain) if r.agent), None)
    text = ""
    if where or steps:
        text = f"{owner}'s PMA" if owner else "The PMA"
        if where:
            text += " (" + ", ".join(where) + ")"
        text += " chose it"
        if steps:
            text += " regressing the goal through " + " → ".join(steps)
        text += "."
    return text


def _explain_message(result: CoalitionResult, message: Message) -> str:
    effect = _events_text(message.effect)
    lines = [
        f"Message {message.id}: {message.sender} asked {message.receiver} to "
        f"{describe_action(message.receiver, message.action, message.args, infinitive=True)}"
        + (f", so that {effect}." if effect else ".")
    ]
    if message.reason:
        cause = f"Why: {plain(message.reason)}"
        detail = [_recognised_from(result.trace, o, message.sender) for o in _obstacles_in(result, message.args)]
        detail = [d for d in detail if d]
        lines.append(cause + (", " + "; ".join(detail) if detail else "") + ".")
    answer = "accepted" if message.accepted else "refused"
    lines.append(f"{message.receiver} {answer}" + (f": {plain(message.answer)}." if message.answer else "."))
    related = [s for s in result.all_steps() if s.message_id == message.id]
    for step in related:
        if step.kind == "message":
            lines.append(f"It is sent in step {step.id}.")
        elif step.kind == "wait":
            lines.append(f"{step.agent} waits for it in step {step.id}.")
        else:
            lines.append(f"{step.agent} answers it in step {step.id}.")
    return "\n".join(lines)


def _explain_plan_step(result: CoalitionResult, step: PlanStep) -> str:
    message: Message | None = None
    if step.message_id is not None:
        try:
            message = result.message(step.message_id)
        except KeyError:
            message = None
    if step.kind == "wait":
        awaited = _events_text(step.effects) or "the requested event"
        head = f"{step.id}: {step.agent} waits until {awaited}"
    elif step.kind == "message" and message is not None:
        head = (
            f"{step.id}: {step.agent} asks {message.receiver} (message {message.id}) to "
            f"{describe_action(message.receiver, message.action, message.args, infinitive=True)}"
        )
    else:
        head = f"{step.id}: {describe_action(step.agent, step.action, step.args)}"
    if step.operator and step.kind != "wait":
        head += f" ({step.operator})"
    lines = [head + "."]

    if message is not None:
        recognised = [
            text
            for text in (
                _recognised_from(result.trace, o, message.sender)
                for o in _obstacles_in(result, message.args, step.args)
            )
            if text
        ]
        because = f": {plain(message.reason)}" if message.reason else ""
        extra = (", " + "; ".join(recognised)) if recognised else ""
        if message.receiver == step.agent and step.kind not in ("message", "wait"):
            # A request merged into a plan that already had the step: the request is not the cause.
            merged = "already" in message.answer.lower()
            link = f"; {message.sender} asked for it too" if merged else f" because {message.sender} asked"
            lines[0] = f"{head}{link} (message {message.id}){because}{extra}."
        elif step.kind == "message":
            answer = "accepted" if message.accepted else "refused"
            lines.append(f"Why{because or ': it cannot do this itself'}{extra}.")
            lines.append(f"{message.receiver} {answer}" + (f": {plain(message.answer)}." if message.answer else "."))
        else:
            lines.append(f"It waits for {message.receiver}, whom it asked in message {message.id}{because}{extra}.")
    if step.serves:
        lines.append(f"It serves the goal event{'s' if len(step.serves) > 1 else ''} {_events_text(step.serves)}.")
    elif step.effects and step.kind != "wait":
        lines.append(f"It makes {_events_text(step.effects)} true, a condition of a later step.")
    reason = plain(step.reason)
    told = "\n".join(lines)
    if reason and reason not in told and not (message is not None and plain(message.reason) in reason):
        lines.append(f"Reason: {reason}.")
    regressions = _regressions(result.trace, step.trace_id)
    if regressions:
        lines.append(regressions)
    if step.kind == "move" and step.path:
        lines.append(
            f"Its path has {len(step.path)} points, length {measure(step.length, 'length')}, "
            f"sharpest turn {measure(step.max_turn_deg, 'angle')}°."
        )
        if step.detour is not None:  # the line `signworld plan` prints under the move
            lines.append(f"{step.detour.text().capitalize()}.")
    return "\n".join(lines)


def explain_step(result: CoalitionResult, step_id: str) -> str:
    """Plain sentences explaining why step ``step_id`` (``"A2.2"``) or message ``"m1"`` is in the plan.

    Raises
    ------
    UnknownStep
        When no step or message has that id; the message lists the valid ids.

    Examples
    --------
    >>> from engine.dependency_graph import DependencyGraph
    >>> from engine.result import CoalitionResult
    >>> from engine.trace import Trace
    >>> from kb import World
    >>> empty = CoalitionResult(False, "no agents", {}, (), (), DependencyGraph(), Trace(), None, World(()))
    >>> try:
    ...     explain_step(empty, "A1.1")
    ... except UnknownStep as error:
    ...     print(error)
    no step 'A1.1' in the plan; the plan has no steps
    """
    wanted = step_id.strip()
    number = _message_id(wanted)
    if number is not None:
        for message in result.messages:
            if message.id == number:
                return _explain_message(result, message)
    for step in result.all_steps():
        if step.id == wanted:
            return _explain_plan_step(result, step)
    ids = valid_ids(result)
    listing = ("valid ids: " + ", ".join(ids)) if ids else "the plan has no steps"
    raise UnknownStep(f"no step {wanted!r} in the plan; {listing}")


__all__ = ["UnknownStep", "describe_action", "explain_step", "valid_ids"]
