"""Pieces of the paper's case study (section 7, ``examples/relocation.sign``) as kb values.

The kb, engine and viewer tests each assemble their own world from these (the kb tests add the
paper's decomposed ``"move 1"``, the viewer tests a hand-made trace), without the parser.
"""

from kb import CausalMatrix, Parameter, Polygon, Significance, SignLink, Variable

X6 = Polygon(((16, 5), (17, 5), (17, 11), (16, 11)))  # the pocket's door: "obstacle 1"
Y3 = Polygon(((30, 16), (32, 16), (32, 24), (30, 24)))  # the barrier's gap: "obstacle 2"
WALLS = (
    Polygon(((0, 16), (17, 16), (17, 17), (0, 17))),
    Polygon(((16, 0), (17, 0), (17, 5), (16, 5))),
    Polygon(((16, 11), (17, 11), (17, 16), (16, 16))),
    Polygon(((30, 0), (32, 0), (32, 16), (30, 16))),
    Polygon(((30, 24), (32, 24), (32, 40), (30, 40))),
)

_a, _from, _to, _o, _p = (Variable(n) for n in ("a", "from", "to", "o", "p"))
MOVE = Significance(
    "move",
    (Parameter("a", "agent"), Parameter("from", "place"), Parameter("to", "place")),
    CausalMatrix(((_a, _from),), ((_a, _to),), procedural=True),
)
DESTROY = Significance(
    "destroy",
    (Parameter("a", "agent"), Parameter("o", "obstacle"), Parameter("p", "place")),
    CausalMatrix(
        ((_a, _p), (_o, _p)),
        ((_a, _p), (_o, SignLink("empty"))),
        procedural=True,
    ),
)
