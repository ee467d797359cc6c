"""``python -m engine.cli ARGS``: the ``signworld`` program."""

import sys

from engine.cli.main import main

sys.exit(main())
