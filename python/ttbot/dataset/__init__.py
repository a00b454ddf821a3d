"""Data sets for the anticipation policies (Wang et al., IROS 2011), built from LCM logs of the
simulated opponent playing rallies against the robot.

    sets.py      which sets: knowledge base (600 strokes of A), train (220 rallies of A),
                 test (172 rallies of A), other players (40 rallies each of B, C, D, E); seeds
    record.py    recording jobs (one simulator run -> one log -> one table), in parallel
    extract.py   log -> usable strokes with their observed series, and rallies
    table.py     the arrays of a set and its deterministic .npz file
    build.py     `ttbot dataset build`: every set, set by set, plus the manifest
    manifest.py  manifest.json: counts, seeds, config hash, code version, sha256 of every file
    loader.py    the paper's feature vector at a time before the hit, and the (X, Z) target
    stats.py     `ttbot dataset stats`: target distribution per region and per player

    from ttbot.dataset import load_set, design_matrix
    kb = load_set("out/data", "knowledge_base")
    X, Y = design_matrix(kb, t_before_hit=0.1)     # (600, 15), (600, 2)
"""

from ttbot.dataset.loader import FEATURES, TARGETS, design_matrix, features_at, load_set, stroke, target

__all__ = ["FEATURES", "TARGETS", "design_matrix", "features_at", "load_set", "stroke", "target"]
