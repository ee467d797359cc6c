"""``python -m engine.cli ARGS``: the ``signworld`` program."""

import sys

from engine.cli.program import main

sys.exit(main())
