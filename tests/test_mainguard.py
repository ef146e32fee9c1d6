"""A script that starts workers without the ``__main__`` guard (docs/reference/python.md).

geardyn forks its workers where it can, so a plain script needs no guard; with other
threads running (zarr's, once a store was written or read) it spawns them, and a spawned
worker runs the script again from its top. That is refused in one line, before a worker or
a store exists; under the guard the same script runs.
"""

import os
import subprocess
import sys
import textwrap

import pytest

pytestmark = pytest.mark.skipif("spawn" not in __import__("multiprocessing").get_all_start_methods(),
                                reason="no spawn start method")

#: A second thread, as zarr's I/O thread is after a store was written: geardyn then spawns.
THREAD = "import threading, time\nthreading.Thread(target=time.sleep, args=(60,), name='busy', daemon=True).start()\n"


def _run(tmp_path, code):
    script = tmp_path / "script.py"
    script.write_text(textwrap.dedent(code))
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    return subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600,
                          cwd=tmp_path, env=env), script


def test_compute_map_in_an_unguarded_script_is_refused_before_the_store_exists(tmp_path):
    r, script = _run(tmp_path, THREAD + textwrap.dedent("""
        from geardyn import compute_map
        from geardyn.errors import GeardynError
        try:
            compute_map(omega=(1.4, 1.5, 3), b=(0.1, 0.2, 2), store="m.zarr", workers=2, progress=False)
        except GeardynError as exc:
            print("REFUSED", exc)
        """))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"REFUSED the workers would start by spawn (this process runs other threads "
                               f"(busy), so geardyn does not fork), and each would run {script} "
                               "again from its top: put the calls that start workers under "
                               "'if __name__ == \"__main__\":', or use one worker (workers=1)"), r.stdout
    assert r.stdout.count("\n") == 1 and not (tmp_path / "m.zarr").exists()


def test_under_the_guard_the_spawned_workers_start(tmp_path):
    r, _ = _run(tmp_path, THREAD + textwrap.dedent("""
        import os
        from geardyn.parallel.executors import process_pool, start_method

        def main():
            with process_pool(2) as pool:
                pid = pool.submit(os.getpid).result()
            print(start_method(), pid != os.getpid())

        if __name__ == "__main__":
            main()
        """))
    assert r.returncode == 0 and r.stdout == "spawn True\n", r.stderr


def test_only_a_call_outside_the_guard_counts(tmp_path):
    """The check reads the script: a call in the body of the guard, or from a function it calls, passes."""
    r, _ = _run(tmp_path, """
        from geardyn.parallel.mainguard import unguarded_script

        def inner():
            return unguarded_script()

        top = inner()
        if "__main__" == __name__:
            print(top is not None, inner() is None)
        """)
    assert r.returncode == 0 and r.stdout == "True True\n", r.stderr


def test_a_script_that_cannot_be_read_any_more_is_refused_naming_it(tmp_path):
    """A spawned worker runs the main script first: gone since it started, it is refused, not a BrokenProcessPool."""
    r, script = _run(tmp_path, THREAD + textwrap.dedent("""
        import os, sys
        os.remove(sys.argv[0])
        from geardyn import compute_map
        from geardyn.errors import GeardynError
        try:
            compute_map(omega=(1.4, 1.5, 3), b=(0.1, 0.2, 2), workers=2, progress=False)
        except GeardynError as exc:
            print("REFUSED", exc)
        """))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"REFUSED the workers would not fork, and a spawned worker runs the main script "
                               f"{script} first, which cannot be read now (FileNotFoundError: "), r.stdout
    assert r.stdout.rstrip().endswith("keep the script where it was started, or use one worker (workers=1)")
