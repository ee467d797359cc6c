"""The kb tests' world: the paper's case study with its decomposed ``"move 1"`` (Table 1).

``tests/support/casestudy.py`` builds it with the loader's own rules (:mod:`kb.build`), so it is
a world the loader produces; ``with_move_1`` adds A1's ``"move 1"`` = ``"move 3"`` then
``"move 3"`` and tunes A2 (``max_depth``, ``angle_ladder``).
"""

from __future__ import annotations

import pytest
from casestudy import relocation_world, with_move_1

from kb.model import World


@pytest.fixture(scope="session")
def world() -> World:
    return with_move_1(relocation_world())
