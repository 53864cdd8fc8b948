"""python -m nexting (also the ``nexting`` command): the paper's experiment, as ``make demo`` runs it.

The C++ main job itself, through the bindings (the same code as the ``critterbot_nexting`` program, so
the same options, run folder and results); its figures are drawn by ``nexting.plot`` when matplotlib
is installed, and its progress bar is tqdm's where tqdm is installed (else the program's own).
``python -m nexting --help`` lists the options, e.g.::

    python -m nexting --steps 20000 --out runs
"""

from __future__ import annotations

import pathlib
import sys
from typing import Any, Callable, Sequence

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


class _TqdmProgress:
    """The step loop's progress as a tqdm bar, made at the first report (a resumed run starts part-way)."""

    def __init__(self, tqdm: Callable[..., Any]) -> None:
        self._tqdm = tqdm
        self._bar: Any = None

    def __call__(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = self._tqdm(total=total, initial=done, unit="step", desc="learning", file=sys.stderr)
        else:
            self._bar.update(done - self._bar.n)
        if done >= total:
            self.close()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


def _tqdm_progress() -> _TqdmProgress | None:
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return _TqdmProgress(tqdm)


def _web_dir() -> str | None:
    """The live view's page and Chart.js as the package installs them (None: a build tree's, read from where
    they were at build time)."""
    web = pathlib.Path(__file__).with_name("web")
    return str(web) if (web / "index.html").is_file() else None


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the main job with these arguments (default: the command line's); returns its exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    sys.stdout.flush()  # the job writes to the same file descriptors from C++
    progress = _tqdm_progress()
    try:
        status: int = _nexting._main_job(["python -m nexting", *args], _draw_figures, progress, _web_dir())
    finally:
        if progress is not None:
            progress.close()  # a run that stopped early (Ctrl-C, the log's end) leaves its bar as it was
    return status


if __name__ == "__main__":
    sys.exit(main())
