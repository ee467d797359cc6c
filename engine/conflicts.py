"""Robot-robot conflicts, exactly in continuous time: where two robots' discs first overlap.

Each robot stands at its start, follows the timed pieces of its moves (straight, at constant
speed) and stands where the last one leaves it. On each interval where two robots both move
linearly their squared distance is a quadratic in time, so the first time it drops below the
clearance is a root of it: no sampling. :func:`engine.simulate.simulate` reports these conflicts,
and :func:`engine.schedule.schedule` plans the moves so that there are none.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from engine.result import CoalitionResult, Conflict
from engine.worldgrid import workspace_of
from kb import World

Pose = tuple[float, float]


def trajectories(world: World, result: CoalitionResult) -> dict[str, list[tuple[float, float, Pose, Pose]]]:
    """Each agent's timed path as ``(t0, t1, p0, p1)`` pieces of its moves, in time order.

    Between pieces (and before the first, after the last) the agent stands where the last one left
    it. Uses the steps' point times, trusting them: the simulator checks them separately.
    """
    out: dict[str, list[tuple[float, float, Pose, Pose]]] = {}
    for spec in world.agents:
        pieces: list[tuple[float, float, Pose, Pose]] = []
        for step in result.steps.get(spec.name, ()):
            if step.kind == "move" and len(step.path) > 1:
                times = step.point_times()
                pieces.extend(zip(times, times[1:], step.path, step.path[1:]))
        out[spec.name] = pieces
    return out


# a piece of a robot's motion prepared for the pair checks: t0, t1, position at t0, velocity,
# and the box it sweeps
_Track = tuple[float, float, float, float, float, float, float, float, float, float]


def _track(start: Pose, pieces: Sequence[tuple[float, float, Pose, Pose]]) -> list[_Track]:
    """The motion as pieces covering ``[0, inf)`` without gaps (standing pieces fill them)."""
    out: list[_Track] = []

    def add(t0: float, t1: float, p0: Pose, p1: Pose) -> None:
        moving = p0 != p1 and math.isfinite(t1) and t1 > t0
        vx, vy = ((p1[0] - p0[0]) / (t1 - t0), (p1[1] - p0[1]) / (t1 - t0)) if moving else (0.0, 0.0)
        out.append(
            (t0, t1, p0[0], p0[1], vx, vy, min(p0[0], p1[0]), min(p0[1], p1[1]), max(p0[0], p1[0]), max(p0[1], p1[1]))
        )

    t, here = min(0.0, pieces[0][0]) if pieces else 0.0, start
    for t0, t1, p0, p1 in pieces:
        if t0 > t:
            add(t, t0, here, here)
        add(t0, t1, p0, p1)
        t, here = t1, p1
    add(t, math.inf, here, here)
    return out


def _first_meeting(
    a: Sequence[_Track], b: Sequence[_Track], clearance: float
) -> tuple[float, Pose, Pose, float] | None:
    limit = clearance * clearance - 1e-9
    i = j = 0
    while i < len(a) and j < len(b):
        ta0, ta1, ax, ay, avx, avy, axmin, aymin, axmax, aymax = a[i]
        tb0, tb1, bx, by, bvx, bvy, bxmin, bymin, bxmax, bymax = b[j]
        lo, hi = max(ta0, tb0), min(ta1, tb1)
        # pieces whose swept boxes stay apart cannot meet
        if (
            hi >= lo
            and axmin - clearance < bxmax
            and bxmin - clearance < axmax
            and aymin - clearance < bymax
            and bymin - clearance < aymax
        ):
            # relative position d(s) = d0 + v s for t = lo + s on [lo, hi]
            pax, pay = ax + avx * (lo - ta0), ay + avy * (lo - ta0)
            pbx, pby = bx + bvx * (lo - tb0), by + bvy * (lo - tb0)
            dx, dy, vx, vy = pax - pbx, pay - pby, avx - bvx, avy - bvy
            qa, qb, qc = vx * vx + vy * vy, 2.0 * (dx * vx + dy * vy), dx * dx + dy * dy
            closest = 0.0 if qa <= 1e-15 else min(max(-qb / (2.0 * qa), 0.0), hi - lo)
            if qa * closest * closest + qb * closest + qc < limit:
                if qc < limit:
                    hit = 0.0
                else:
                    # the first root of qa s² + qb s + qc = clearance²
                    disc = max(qb * qb - 4.0 * qa * (qc - limit), 0.0)
                    hit = max((-qb - math.sqrt(disc)) / (2.0 * qa), 0.0)
                nearest = math.sqrt(max(qa * closest * closest + qb * closest + qc, 0.0))
                return (lo + hit, (pax + avx * hit, pay + avy * hit), (pbx + bvx * hit, pby + bvy * hit), nearest)
        if ta1 <= tb1:
            i += 1
        else:
            j += 1
    return None


def first_conflict(
    a_start: Pose,
    a_pieces: Sequence[tuple[float, float, Pose, Pose]],
    b_start: Pose,
    b_pieces: Sequence[tuple[float, float, Pose, Pose]],
    clearance: float,
) -> tuple[float, Pose, Pose, float] | None:
    """The first time two moving points come closer than ``clearance``, exactly.

    Each point stands at its start, follows its pieces ``(t0, t1, p0, p1)`` (straight, at constant
    speed) and stands at the end of the last. On each interval where both move linearly the squared
    distance is a quadratic in time; its minimum on the interval is compared with ``clearance²``,
    and the first time it drops below is the root of the quadratic.

    Returns ``(time, pose_a, pose_b, distance)``: when they first come too close, where each is then,
    and the smallest distance between them on that piece; or None.

    Examples
    --------
    >>> round(first_conflict((0.0, 0.0), [(0.0, 10.0, (0.0, 0.0), (10.0, 0.0))],
    ...                      (10.0, 0.0), [(0.0, 10.0, (10.0, 0.0), (0.0, 0.0))], 1.0)[0], 6)
    4.5
    """
    return _first_meeting(_track(a_start, a_pieces), _track(b_start, b_pieces), clearance)


def find_conflicts(
    world: World,
    result: CoalitionResult,
    radius: float | None = None,
    pieces: Mapping[str, Sequence[tuple[float, float, Pose, Pose]]] | None = None,
) -> tuple[Conflict, ...]:
    """The first conflict of every pair of robots (declaration order), exactly in continuous time.

    ``radius`` defaults to the workspace's agent radius; ``pieces`` to :func:`trajectories`.
    """
    if radius is None:
        radius = workspace_of(world).agent_radius if world.workspace is not None else 0.0
    if radius <= 0:
        return ()
    motions = pieces if pieces is not None else trajectories(world, result)
    specs = world.agents
    tracks = {spec.name: _track(spec.position, motions.get(spec.name, ())) for spec in specs}
    boxes = {
        name: (min(p[6] for p in track), min(p[7] for p in track), max(p[8] for p in track), max(p[9] for p in track))
        for name, track in tracks.items()
    }
    found: list[Conflict] = []
    reach = 2.0 * radius
    for index, first in enumerate(specs):
        for second in specs[index + 1 :]:
            ba, bb = boxes[first.name], boxes[second.name]
            # robots whose whole trajectories stay apart cannot meet
            if ba[0] - reach >= bb[2] or bb[0] - reach >= ba[2] or ba[1] - reach >= bb[3] or bb[1] - reach >= ba[3]:
                continue
            hit = _first_meeting(tracks[first.name], tracks[second.name], reach)
            if hit is not None:
                t, pa, pb, distance = hit
                found.append(Conflict(first.name, second.name, t, ((pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2), distance))
    return tuple(found)


__all__ = ["find_conflicts", "first_conflict", "trajectories"]
