"""python -m nexting (also the ``nexting`` command): the paper's experiment, as ``make demo`` runs it.

The C++ main job itself, through the bindings (the same code as the ``critterbot_nexting`` program, so
the same options, progress bar, run folder and results); its figures are drawn by ``nexting.plot``
when matplotlib is installed. ``python -m nexting --help`` lists the options, e.g.::

    python -m nexting --steps 20000 --out runs
"""

from __future__ import annotations

import sys
from typing import Sequence

from . import _nexting


def _draw_figures(folder: str, off_policy: bool) -> bool:
    try:
        from . import plot
    except ImportError as error:
        print(f"nexting: no figures: {error}", file=sys.stderr)
        return False
    print(plot.off_policy_figures(folder) if off_policy else plot.run_figures(folder))
    sys.stdout.flush()
    return True


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the main job with these arguments (default: the command line's); returns its exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    sys.stdout.flush()  # the job writes to the same file descriptors from C++
    status: int = _nexting._main_job(["python -m nexting", *args], _draw_figures)
    return status


if __name__ == "__main__":
    sys.exit(main())
