"""What the data sets are: per set, who plays, what is counted, how many, and the seeds.

The anticipation paper (Wang et al., IROS 2011, Sec. V) learns from a knowledge base of 600
opponent strokes and evaluates on a training set of 220 rallies and a test set of 172 rallies of
the same player, and on rallies of other players. Here every set is recorded from its own
simulator runs ("jobs"); a job is ``(set, player, seed, duration)`` and its content depends on
nothing else, so a set is fixed by the build seed alone:

    job seed = build_seed * 1_000_000 + part_index * 10_000 + k      (k = 0, 1, 2, ...)

`part_index` numbers every (set, player) part, so no two parts share a seed, and a set takes the
units (strokes or rallies) of jobs k = 0, 1, ... in order until its count is reached. How many
jobs run (and how many at once) changes the wall time, not the content.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

STROKES = "strokes"  # the unit of the knowledge base: usable opponent strokes
RALLIES = "rallies"  # the unit of rally sets: rallies whose first stroke is usable

SEED_STRIDE = 1_000_000
PART_STRIDE = 10_000  # jobs per part at most


@dataclass(frozen=True)
class Part:
    """One player's share of a set."""

    player: str
    count: int  # units wanted
    index: int  # unique over all parts of all sets (seed block)


@dataclass(frozen=True)
class SetSpec:
    name: str
    unit: str  # STROKES or RALLIES
    parts: Tuple[Part, ...]
    job_duration_s: float  # simulated seconds per recording job
    units_per_job: float  # a guess used only to plan the first round of jobs

    @property
    def count(self) -> int:
        return sum(p.count for p in self.parts)


# A rally of the opponent against the robot's fixed middle pose lasts a few seconds; 60 s jobs
# give tens of units each, few enough that the last round wastes little, and each job's log
# (~0.4 MB/s of simulated time) stays small until it is extracted and deleted.
JOB_DURATION_S = 60.0


def default_sets(more_strokes: int = 0) -> List[SetSpec]:
    """The paper's sets, in build order (the order the manifest lists them); with
    `more_strokes`, a last set of that many further strokes of player A, the recordings that grow
    the knowledge base (``ttbot gp update``; its own seed block, so the others do not change)."""
    more = [SetSpec("more_strokes", STROKES, (Part("A", more_strokes, 7),), JOB_DURATION_S, 15.0)] if more_strokes else []
    return [
        SetSpec("knowledge_base", STROKES, (Part("A", 600, 0),), JOB_DURATION_S, 15.0),
        SetSpec("train", RALLIES, (Part("A", 220, 1),), JOB_DURATION_S, 10.0),
        SetSpec("test", RALLIES, (Part("A", 172, 2),), JOB_DURATION_S, 10.0),
        SetSpec("other_players", RALLIES,
                tuple(Part(p, 40, 3 + i) for i, p in enumerate("BCDE")), JOB_DURATION_S, 10.0),
    ] + more


def job_seed(build_seed: int, part: Part, k: int) -> int:
    """The simulator seed of job `k` of `part` (disjoint over parts, see the module doc)."""
    if not 0 <= k < PART_STRIDE:
        raise ValueError(f"job index {k} outside [0, {PART_STRIDE}): a part needs too many jobs")
    if part.index * PART_STRIDE >= SEED_STRIDE:
        raise ValueError(f"part index {part.index} too large for the seed layout")
    if build_seed < 0:
        raise ValueError("the build seed must be >= 0")
    return build_seed * SEED_STRIDE + part.index * PART_STRIDE + k
