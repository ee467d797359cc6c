"""The bridge from the sign world's workspace description to the grid's workspace."""

from __future__ import annotations

import shapely

from grid.workspace import Obstacle, Workspace
from kb import World


def workspace_of(world: World) -> Workspace:
    """The grid workspace described by ``world`` (obstacle ids follow declaration order).

    Raises
    ------
    ValueError
        When the world declares no workspace.
    """
    spec = world.workspace
    if spec is None:
        raise ValueError("the world declares no workspace")
    obstacles = tuple(
        Obstacle(
            id=index,
            polygon=shapely.Polygon(obstacle.polygon.vertices),
            type=obstacle.type,
            name=obstacle.name,
        )
        for index, obstacle in enumerate(spec.obstacles)
    )
    return Workspace(
        bounds=spec.bounds,
        resolution=spec.resolution,
        agent_radius=spec.agent_radius,
        obstacles=obstacles,
    )
