"""Shared fixtures of the engine tests: the paper's case study (tests/support/casestudy.py).

The world is the one ``examples/relocation.sign`` loads to, built without the parser, so engine
tests do not depend on ``signlang``: A1 starts in a pocket whose door is "obstacle 1";
"obstacle 2" closes the gap of a barrier; only A2 can destroy ``ot1`` obstacles.
"""

from __future__ import annotations

import pytest
from casestudy import DESTROY, MOVE, relocation_start, relocation_world

from kb import KnowledgeBase, Significance, Situation, World

__all__ = ["relocation_start", "relocation_world"]  # tests/engine/test_pma.py loads them from here


@pytest.fixture
def relocation() -> World:
    return relocation_world()


@pytest.fixture
def kb_a1(relocation: World) -> KnowledgeBase:
    return relocation.knowledge_base("A1")


@pytest.fixture
def kb_a2(relocation: World) -> KnowledgeBase:
    return relocation.knowledge_base("A2")


@pytest.fixture
def start() -> Situation:
    """A1 at X4, A2 at X5, "obstacle 1" at X6, "obstacle 2" at Y3."""
    return relocation_start()


@pytest.fixture
def move_significance() -> Significance:
    return MOVE


@pytest.fixture
def destroy_significance() -> Significance:
    return DESTROY
