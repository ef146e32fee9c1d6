"""Compile every model's kernels into the cache now: ``python -m geardyn.kernel``.

The install step (the Makefile's venv target) runs this, so that a user's
first command loads the kernels instead of compiling them (a cold compile
takes tens of seconds per model): every registered model's, and the one
kernel of every gear train (`geardyn.models.train`). Prints what it did and
how long it took.
"""

import time

from geardyn import models
from geardyn.kernel import _cache
from geardyn.numerics.integrate import warm_up


def main() -> None:
    from geardyn.models import train
    from geardyn.physical.trainfile import train_from_mapping

    for name in models.NAMES:
        t0 = time.perf_counter()
        warm_up(models.get(name))
        print(f"geardyn: kernels of model {name!r} ready in {time.perf_counter() - t0:.1f} s "
              f"(cache: {_cache.CACHE_DIR})")
    t0 = time.perf_counter()        # the trains' kernel: one for every train, whatever its size
    warm_up(train.load(train_from_mapping(train.WARM_UP_TRAIN)))
    marker = train.compile_marker()
    if marker is not None:
        marker.touch()
    print(f"geardyn: kernels of every gear train ready in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
