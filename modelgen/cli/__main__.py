"""``python -m modelgen.cli``: the ``nnvsic`` command."""

import sys

from modelgen.cli.main import main

sys.exit(main())
