"""The ``nnvsic`` command line: :func:`main` and the parser (:mod:`modelgen.cli.main`).

``main`` holds the parser and the model commands (generate, export, poses, bench);
:mod:`modelgen.cli.sim` the simulator's (simulate, campaign, sweep), :mod:`modelgen.cli.scene`
the scene tools' (rest-pose, check), :mod:`modelgen.cli.args` the checks they share.
"""

from modelgen.cli.main import build_parser, main, one_line, synopsis

__all__ = ["build_parser", "main", "one_line", "synopsis"]
