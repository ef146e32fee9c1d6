"""The curves of a plane on several processes, kept as one process keeps them (`Plan`).

One process (`find_curves` with one worker) runs the seeding diagrams, then takes
their seeds in order, diagram by diagram and each diagram's seeds in its order, and
continues the curve of a seed unless the seed lies on a curve kept before it
(`seeding._on_curve`, which matches only curves of the seed's kind, period and test).
A `Plan` keeps exactly those curves while the diagrams and the curves run together
on a pool:

- a seed's curve depends on the seed alone (`continue_curve` is deterministic and
  gives the same curve in any process), so it may be computed before its turn;
- the curves are *kept* strictly in the seeds' order: at its turn a seed is checked
  against every curve kept before it, and a curve computed ahead whose seed turns
  out to lie on an earlier curve is dropped, since one process would never have
  computed it;
- a worker that frees up gets, in this order: the seed whose turn it is, the next
  diagram, then a seed ahead of its turn, the one least likely to be dropped (no
  earlier undecided seed of its kind, period and test: then it cannot be dropped,
  as the only curves kept before it that it was not checked against are of other
  kinds; else the fewest such seeds). A seed that lies on a curve already kept is
  never handed out.

With one worker nothing is computed ahead: the seed whose turn it is or the diagram
it waits for is always the next task, so the in-process run is the serial one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any
from collections.abc import Callable

#: Task kinds of `Plan.next_task`.
DIAGRAM, CURVE = "diagram", "curve"


@dataclass(eq=False)
class Item:
    """A seed of a diagram and what became of it."""

    seed: Any                  # seeding.Seed
    problem: Any               # its CurveProblem (this process's, for the checks)
    order: tuple[int, int]     # (diagram, index in the diagram)
    status: str = "new"        # new, running, done (computed, not yet kept), skipped, kept
    result: Any = None         # (curve or None, problem) from the task, or the exception it raised
    failed: bool = False
    checked: int = 0           # kept curves it was checked against
    cache: dict = field(default_factory=dict)   # the check's own cache (the seed's orbit)

    @property
    def key(self) -> tuple:
        return self.seed.kind, self.seed.period, self.seed.test


class Plan:
    """The bookkeeping of `find_curves` on several workers (see the module docstring).

    ``diagrams``: how many seeding diagrams there are (their results arrive by
    `diagram_done`); ``make_problem(seed)``: the seed's CurveProblem;
    ``on_curve(item, curve, problem)``: whether the item's seed lies on a kept curve.
    """

    def __init__(self, diagrams: int, make_problem: Callable, on_curve: Callable):
        self.lines: list[list[Item] | None] = [None] * diagrams
        self.diagram_notes: list[str | None] = [None] * diagrams
        self.diagram_status = ["new"] * diagrams
        self.make_problem, self.on_curve = make_problem, on_curve
        self.kept: list[tuple[Any, Any]] = []     # (curve, problem) in the seeds' order
        self.notes: list[str] = []                # the seeds' notes, in the seeds' order
        self.turn = (0, 0)                        # (diagram, index) of the next seed to decide
        self.decided = 0                          # seeds decided (skipped or kept)

    # -- what arrives ------------------------------------------------------------------
    def diagram_done(self, d: int, seeds: list, note: str | None) -> None:
        self.diagram_status[d] = "done"
        self.diagram_notes[d] = note
        self.lines[d] = [Item(s, self.make_problem(s), (d, i)) for i, s in enumerate(seeds)]

    def curve_done(self, item: Item, result: Any, failed: bool = False) -> None:
        if item.status == "running":         # (not one decided meanwhile: skipped, dropped)
            item.status, item.result, item.failed = "done", result, failed

    def started(self, task) -> None:
        kind, what = task
        if kind == DIAGRAM:
            self.diagram_status[what] = "running"
        else:
            what.status = "running"

    # -- progress ----------------------------------------------------------------------
    @property
    def finished(self) -> bool:
        return self.turn[0] == len(self.lines)

    def counts(self) -> tuple[int, int]:
        """(tasks decided, tasks known): diagrams done and seeds decided, of the diagrams and
        the seeds found so far."""
        done = sum(s == "done" for s in self.diagram_status)
        known = sum(len(line) for line in self.lines if line is not None)
        return done + self.decided, len(self.lines) + known

    def all_notes(self) -> list[str]:
        """The diagrams' notes, then the seeds' (the order of the one-process run)."""
        return [n for n in self.diagram_notes if n] + self.notes

    # -- the serial order --------------------------------------------------------------
    def _on_kept(self, item: Item) -> bool:
        """Whether the item's seed lies on a kept curve (each kept curve is checked once)."""
        if item.status == "skipped":
            return True
        while item.checked < len(self.kept):
            curve, problem = self.kept[item.checked]
            item.checked += 1
            if self.on_curve(item, curve, problem):
                item.status = "skipped"
                return True
        return False

    def advance(self) -> None:
        """Decide the seeds whose turn it is, as far as their diagrams and curves are there."""
        while not self.finished:
            d, i = self.turn
            line = self.lines[d]
            if line is None:
                return                          # its diagram still runs
            if i == len(line):
                self.turn = (d + 1, 0)
                continue
            item = line[i]
            if not self._on_kept(item):
                if item.status != "done":
                    return                      # to be computed, or still running
                if item.failed:
                    raise item.result           # what the one-process run would have raised
                curve, problem = item.result
                if curve is None:
                    s = item.seed
                    self.notes.append(f"{s.kind} P{s.period} seed at {s.origin} did not correct")
                else:
                    self.kept.append((curve, problem))
                item.status = "kept"
            item.result = None
            self.decided += 1
            self.turn = (d, i + 1)

    # -- what to run next --------------------------------------------------------------
    def next_task(self):
        """(DIAGRAM, index) or (CURVE, item) for a free worker, or None when nothing is left to
        start (see the module docstring for the order)."""
        if self.finished:
            return None
        d, i = self.turn
        line = self.lines[d]
        if line is not None and i < len(line) and line[i].status == "new" and not self._on_kept(line[i]):
            return CURVE, line[i]
        for k, status in enumerate(self.diagram_status):
            if status == "new":
                return DIAGRAM, k
        best, best_score = None, None
        undecided: dict[tuple, int] = {}       # key -> undecided seeds met so far (in order)
        unknown = False                        # a diagram before this one still runs
        for k in range(d, len(self.lines)):
            line = self.lines[k]
            if line is None:
                unknown = True
                continue
            for item in line[(i if k == d else 0):]:
                if item.status in ("skipped", "kept"):
                    continue
                if item.status == "new" and not self._on_kept(item):
                    score = (unknown, undecided.get(item.key, 0))
                    if best_score is None or score < best_score:
                        best, best_score = item, score
                if item.status != "skipped":
                    undecided[item.key] = undecided.get(item.key, 0) + 1
        return None if best is None else (CURVE, best)
