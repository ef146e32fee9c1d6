"""Whether a spawned worker would run the caller's script again: the ``__main__`` guard.

A process started by spawn (or forkserver) imports the parent's main module
before it runs its task, so a script that starts workers from its top-level
code without ``if __name__ == "__main__":`` starts them again in every worker,
which fails (Python's "bootstrapping phase" error, seen as BrokenProcessPool).
geardyn forks where it can, so a plain script needs no guard; it spawns when
this process runs other threads, and a script that has already written or read
a Zarr store runs zarr's I/O threads. `check_guard` refuses that case in one
line that says what to do, before any worker starts.
"""

from __future__ import annotations

import ast
import inspect
import sys
import threading
from pathlib import Path

from geardyn.errors import GeardynError


def check_guard(method: str, requested: str | None) -> None:
    """Refuse workers started by ``method`` that would re-run an unguarded script (a no-op for fork)."""
    if method == "fork":
        return
    script = unguarded_script()
    if script is None:
        return
    others = [t.name for t in threading.enumerate() if t is not threading.main_thread()]
    why = (f"start_method={requested!r}" if requested is not None else
           f"this process runs other threads ({', '.join(others[:3])}{', ...' if len(others) > 3 else ''}), "
           "so geardyn does not fork")
    raise GeardynError(f"the workers would start by {method} ({why}), and each would run {script} again from "
                       "its top: put the calls that start workers under 'if __name__ == \"__main__\":', "
                       "or use one worker (workers=1)")


def unguarded_script() -> str | None:
    """The main script, when a worker started by spawn would run the call being made now again.

    That is: the main module is a file that spawn re-imports (not an interactive
    session, ``python -c``, a notebook or a package's ``__main__``, which spawn
    leaves alone), and its top-level code is at a line outside the body of an
    ``if __name__ == "__main__":`` block. None in every other case. A script
    whose source cannot be read (deleted, moved, unreadable since it started)
    is refused naming it: a spawned worker must run it to start, and would fail.
    """
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    name = getattr(getattr(main, "__spec__", None), "name", None) or ""
    if path is None or name == "__main__" or name.endswith(".__main__") or Path(path).stem == "ipython":
        return None
    frame = inspect.currentframe()
    while frame is not None and not (frame.f_globals is vars(main) and frame.f_code.co_name == "<module>"):
        frame = frame.f_back
    if frame is None:
        return None
    line = frame.f_lineno
    try:
        tree = ast.parse(Path(path).read_text())
    except (OSError, SyntaxError, ValueError, UnicodeDecodeError) as exc:
        raise GeardynError(f"the workers would not fork, and a spawned worker runs the main script {path} "
                           f"first, which cannot be read now ({type(exc).__name__}: {exc}): keep the script "
                           "where it was started, or use one worker (workers=1)") from None
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and _is_main_test(node.test) \
                and node.body[0].lineno <= line <= node.body[-1].end_lineno:
            return None
    return path


def _is_main_test(test) -> bool:
    """``__name__ == "__main__"`` (either way round)."""
    if not (isinstance(test, ast.Compare) and len(test.ops) == 1 and isinstance(test.ops[0], ast.Eq)):
        return False
    sides = [test.left, test.comparators[0]]
    names = [s.id for s in sides if isinstance(s, ast.Name)]
    values = [s.value for s in sides if isinstance(s, ast.Constant)]
    return names == ["__name__"] and values == ["__main__"]
