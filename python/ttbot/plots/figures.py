"""``ttbot figures [--data DIR] [--out DIR] [--only NAME ...] [--rerun]``: every PNG of
``docs/figures`` redrawn from its saved result, ``DATA/<name>.json`` -> ``OUT/<name>.png``.

Each JSON is what the figure's command writes with ``--json`` (its draw function takes exactly
that), except ``anticipation_online``: ``{"online": ..., "frozen": ...}``, the two run summaries
``ttbot anticipation online`` writes as ``online.json`` and ``frozen.json`` (with ``--seeds``
several: ``{"runs": [{"seed", "online", "frozen"}, ...]}``, from each ``seed_<S>/``). ``DATA/README.md``
says which command and settings produced each one.

``--rerun`` first re-runs the evaluations that take minutes (:data:`RERUN`) into ``DATA``; the
learning jobs' results (the GP's Fig. 7, the anticipation table, online LSTD-Q, striking Fig. 2)
take hours and are redrawn from their saved JSONs only.

Exit status 2, naming the file, when a figure's JSON is missing, is not JSON, lacks what its figure
needs, or has no figure of that name; the other figures are still drawn.
"""

from __future__ import annotations

import importlib
import json
import logging
from pathlib import Path
from typing import Callable, Dict, List, Optional

from ttbot import atomic_io

logger = logging.getLogger(__name__)


def _online(r, path):
    from ttbot.anticipation import online_play

    if "runs" in r:  # several seeds: [{"seed", "online", "frozen"}]
        online_play.plot_runs(r["runs"], path)
    else:
        online_play.plot(r["online"], r["frozen"], path)


def _lazy(module: str, function: str = "draw") -> Callable:
    """`module.function`, imported when first drawn (matplotlib and the learning jobs load slowly)."""
    def draw(r, path):
        getattr(importlib.import_module(module), function)(r, path)

    return draw


#: Figure name (DATA/<name>.json, OUT/<name>.png) -> its draw function.
FIGURES: Dict[str, Callable] = {
    "launcher_matrix": _lazy("ttbot.plots.launcher_plot"),
    "launcher_forehand": _lazy("ttbot.plots.launcher_plot"),
    "reaction_curve": _lazy("ttbot.plots.reaction_curve_plot"),
    "cues": _lazy("ttbot.plots.cue_plot"),
    "perception": _lazy("ttbot.plots.perception_plot"),
    "rallies": _lazy("ttbot.plots.rallies_plot"),
    "faults": _lazy("ttbot.plots.faults_plot"),
    "gp_fig7": _lazy("ttbot.anticipation.plot", "figure7"),
    "anticipation_table": _lazy("ttbot.anticipation.reaction_plot", "figures"),
    "anticipation_online": _online,
    "striking_fig2_forehand": _lazy("ttbot.striking.experiment", "plot"),
    "striking_fig2_backspin": _lazy("ttbot.striking.experiment", "plot"),
}

#: The evaluations ``--rerun`` runs (about 30 min in all on one worker), as ``ttbot`` arguments;
#: ``--json`` and ``--workers`` are added; ``{dataset}`` is ``--dataset``. The sizes are README's;
#: the perception run skips the latency stages, which its figure does not show.
RERUN: Dict[str, List[str]] = {
    "launcher_matrix": ["eval", "launcher", "--matrix", "--serves", "100"],
    "launcher_forehand": ["eval", "launcher", "--serves", "100", "--region", "forehand", "--pose", "forehand"],
    "reaction_curve": ["eval", "reaction-curve", "--serves", "100"],
    "cues": ["dataset", "cues", "{dataset}"],
    "rallies": ["rallies", "--duration", "60"],
    "faults": ["eval", "faults"],
    "perception": ["eval", "perception", "--no-bench"],
}


def rerun(data: Path, names: List[str], dataset: Path, workers: Optional[int]) -> None:
    from ttbot import cli

    for name in names:
        argv = [a.replace("{dataset}", str(dataset)) for a in RERUN[name]] + ["--json", str(data / f"{name}.json")]
        if name != "cues":
            argv += ["--workers", str(workers or 1)]
        logger.info("ttbot %s", " ".join(argv))
        rc = cli.main(["--no-progress", *argv])
        if rc != 0:
            raise ValueError(f"ttbot {' '.join(argv)}: exit status {rc}")


def draw_one(name: str, data: Path, out: Path) -> Path:
    """Redraws OUT/<name>.png from DATA/<name>.json; ValueError naming the file when it cannot."""
    src = data / f"{name}.json"
    if name not in FIGURES:
        raise ValueError(f"{src}: no figure is named {name!r} (known: {', '.join(FIGURES)})")
    if not src.is_file():
        raise ValueError(f"{src}: missing (the JSON of figure {name!r})")
    try:
        result = json.loads(src.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ValueError(f"{src}: not JSON: {e}") from None
    png = out / f"{name}.png"
    out.mkdir(parents=True, exist_ok=True)
    try:
        with atomic_io.replacing(png, suffix=".png") as tmp:  # .png: matplotlib takes the format from it
            FIGURES[name](result, tmp)
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as e:
        what = f"lacks {e}" if isinstance(e, KeyError) else f"{type(e).__name__}: {e}"
        raise ValueError(f"{src}: not a {name} result ({what})") from None
    return png


def run(data: Path, out: Path, only: Optional[List[str]] = None, do_rerun: bool = False,
        dataset: Path = Path("data"), workers: Optional[int] = None) -> int:
    data, out = Path(data), Path(out)
    if only:
        names = list(only)
    else:
        found = sorted(p.stem for p in data.glob("*.json")) if data.is_dir() else []
        names = list(FIGURES) + [n for n in found if n not in FIGURES]  # an unknown JSON is an error too
    if do_rerun:
        rerun(data, [n for n in names if n in RERUN], dataset, workers)
    failed = []
    for name in names:
        try:
            print(draw_one(name, data, out))
        except ValueError as e:
            logger.error("ttbot figures: %s", e)
            failed.append(f"{data / name}.json")
    if failed:
        raise ValueError(f"{len(failed)} of {len(names)} figures not drawn: {', '.join(failed)}")
    return 0


def _cmd(args) -> int:
    return run(args.data, args.out, args.only, args.rerun, args.dataset, args.workers)


def add_parser(sub) -> None:
    f = sub.add_parser("figures", help="redraw every PNG of docs/figures from its saved JSON (--rerun: "
                                       "re-run the cheap evaluations first)")
    f.add_argument("--data", type=Path, default=Path("docs/figures/data"), metavar="DIR",
                   help="the saved results, <name>.json (default docs/figures/data)")
    f.add_argument("--out", type=Path, default=Path("docs/figures"), metavar="DIR",
                   help="where the PNGs go, <name>.png (default docs/figures)")
    f.add_argument("--only", nargs="+", metavar="NAME", help=f"only these figures: {', '.join(FIGURES)}")
    f.add_argument("--rerun", action="store_true",
                   help=f"first re-run the evaluations of {', '.join(RERUN)} into DATA (minutes; "
                        "the learning jobs' JSONs are kept)")
    f.add_argument("--dataset", type=Path, default=Path("data"), metavar="DIR",
                   help="the data set of `ttbot dataset cues` for --rerun (default data)")
    f.add_argument("--workers", type=int, help="parallel runs of --rerun (default 1)")
    f.set_defaults(func=_cmd)
