"""The long jobs at a small size, for the kill test (ttbot.kill_resume), and ``ttbot kill-test``.

Each job is its command as a user types it (``ttbot ...``; the data set build through its
function, as the command records the paper's full sets), writing into the folder the test gives
it. They run in this order, later ones reading what earlier ones made (their reference runs):

    dataset      ttbot.dataset.build: a knowledge base of 6 strokes and 3 training rallies
    calib        ttbot calib write DIR (the C++ writer, common/atomic_file.h)
    gp-fit       ttbot gp fit DATA --out gp.model (a small budget)
    gp-update    ttbot gp update gp.model DATA --set train --refit --out gp2.model
    outcomes     ttbot anticipation outcomes DATA --sets train --reps 1 --step 6 (two workers)
    train-racket ttbot train-racket --strokes 2 --out racket.yaml (~50 s a run)
    striking-learn ttbot striking learn --runs 1 --trials 12 --capacity 5 --frozen-serves 6 (~15 s;
                 a private network namespace, so root; the resume replays the saved trials)
    anticipation-learn  ttbot anticipation learn DATA --folds 3 --centres 4 8 (the outcomes job's 23
                 training states are too few for the default grid's K of 25 to 100)
    anticipation-play   ttbot anticipation play DATA --policy ... --duration 20 --seeds 1 2 (projected
                 vision; ~25 s; a killed run starts its seed again)
    anticipation-online ttbot anticipation online DATA --player C --duration 20 --lspi-every 5 (~25 s;
                 a private network namespace, so root; the resume replays the plays it has)

Volatile (not compared): striking learn's LCM logs (streams, cut short by a kill, their event
times the wall clock's), its ttbot-rt and learner output, the learner's summary, the name of the
namespace a start runs in, and ``striking.timings.json`` (wall-clock figures). Rewritten: its
state (trials.json, database.striking), replaced after every stroke; a kill inside a replacement
leaves them unlisted, and they must then parse whole (the database with its checksum).

Volatile too: anticipation learn's JSON summary (wall-clock timings beside the policy's figures);
play's run logs and timings; online's LCM logs, ttbot-rt's task tables, ready files, namespace
records, timings and the learner's summary.

    ttbot kill-test [--kills 20] [--jobs NAME ...] [--root DIR] [--seed 1] [--json PATH]

exits 1 when any check failed, naming it.
"""

from __future__ import annotations

import logging
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Dict, List, Sequence

if TYPE_CHECKING:  # the harness is imported when a kill test runs, not when the CLI starts
    from ttbot.kill_resume import Job, KillReport

logger = logging.getLogger(__name__)

ORDER = ("dataset", "calib", "gp-fit", "gp-update", "outcomes", "train-racket", "striking-learn", "anticipation-learn",
         "anticipation-play", "anticipation-online")

_DATASET_SCRIPT = """
import sys
from ttbot.dataset import build, sets
specs = [sets.SetSpec('knowledge_base', sets.STROKES, (sets.Part('A', 6, 0),), 20.0, 4.0),
         sets.SetSpec('train', sets.RALLIES, (sets.Part('A', 3, 1),), 20.0, 2.0)]
build.build(sys.argv[1], seed=3, workers=1, specs=specs)
"""


def _ttbot(*args: str) -> List[str]:
    return [sys.executable, "-m", "ttbot", "--no-progress", *args]


def jobs(root: Path) -> Dict[str, Job]:
    """The jobs; inputs come from the reference runs of the jobs before (ROOT/<job>/reference)."""
    from ttbot.kill_resume import Job  # noqa: F811

    data = str(root / "dataset" / "reference" / "data")
    gp = str(root / "gp-fit" / "reference" / "gp.model")
    outcomes = str(root / "outcomes" / "reference" / "outcomes")
    policy = str(root / "anticipation-learn" / "reference" / "policy.model")
    inputs = (data, "--outcomes", outcomes, "--gp", gp)
    return {j.name: j for j in [
        # The recordings (data/logs) are renamed into place when complete and deleted once the
        # set is extracted: the reference run ends without them, so they are not compared.
        Job("dataset", lambda d: [sys.executable, "-c", _DATASET_SCRIPT, str(d / "data")], volatile=("data/logs/*",)),
        Job("calib", lambda d: _ttbot("calib", "write", str(d / "calib"))),
        Job("gp-fit", lambda d: _ttbot("gp", "fit", data, "--out", str(d / "gp.model"), "--budget", "30",
                                       "--n-opt", "300", "--restarts", "2")),
        Job("gp-update", lambda d: _ttbot("gp", "update", gp, data, "--set", "train", "--refit", "--out",
                                          str(d / "gp2.model"), "--budget", "30", "--n-opt", "300",
                                          "--restarts", "2")),
        Job("outcomes", lambda d: _ttbot("anticipation", "outcomes", data, "--out", str(d / "outcomes"),
                                         "--sets", "train", "--reps", "1", "--step", "6", "--workers", "2")),
        Job("train-racket", lambda d: _ttbot("train-racket", "--strokes", "2", "--out", str(d / "racket.yaml"))),
        Job("striking-learn", lambda d: _ttbot("striking", "learn", "--runs", "1", "--trials", "12", "--capacity", "5",
                                               "--frozen-serves", "6", "--seed", "3", "--workers", "1",
                                               "--out", str(d / "striking")),
            volatile=("striking/run*/*.lcmlog", "striking/run*/*.txt", "striking/run*/learner.json",
                      "striking/run*/learner.ready", "striking/run*/learn.netns", "striking/*.timings.json"),
            rewritten=("striking/run*/state/trials.json", "striking/run*/state/database.striking"),
            complete=_striking_state_complete),
        Job("anticipation-learn", lambda d: _ttbot("anticipation", "learn", *inputs, "--out", str(d / "policy.model"),
                                                   "--json", str(d / "learn.json"), "--folds", "3", "--centres", "4", "8"),
            volatile=("learn.json",)),
        Job("anticipation-play", lambda d: _ttbot("anticipation", "play", *inputs, "--policy", policy, "--player", "A",
                                                  "--duration", "20", "--seeds", "1", "2", "--vision", "projected",
                                                  "--out", str(d / "runs"), "--json", str(d / "play.json")),
            volatile=("runs/*", "play.timings.json")),
        # --out relative: the run folder is the working directory, and ttbot-rt's configs name it.
        Job("anticipation-online", lambda d: _ttbot("anticipation", "online", *inputs, "--policy", policy, "--player", "C",
                                                    "--duration", "20", "--lspi-every", "5", "--out", "online"),
            volatile=("online/*.lcmlog", "online/*.rt.txt", "online/*.ready", "online/*.timings.json", "online/*.netns",
                      "online/*.learner.json")),
    ]}


def _striking_state_complete(path: Path):
    """What is wrong with a striking learner's state file (None: it is whole): trials.json parses
    with its trials and database; database.striking passes ttbot-rt's checks, its checksum among them."""
    import json

    from ttbot.striking.database import Database

    try:
        if path.name == "database.striking":
            Database.load(path)
        elif not {"trials", "database"} <= set(json.loads(path.read_text())):
            return "no trials or database"
    except (ValueError, UnicodeDecodeError) as e:
        return str(e)
    return None


def run_suite(root: Path, names: Sequence[str], kills: int, seed: int) -> List[KillReport]:
    """kill_test of each named job in ORDER (the inputs of a job are made when it needs them)."""
    from ttbot.kill_resume import kill_test

    root = Path(root).resolve()
    catalogue = jobs(root)
    unknown = [n for n in names if n not in catalogue]
    if unknown:
        raise ValueError(f"--jobs: unknown {', '.join(unknown)} (known: {', '.join(ORDER)})")
    learned = ["dataset", "gp-fit", "outcomes", "anticipation-learn"]
    needs = {"gp-fit": ["dataset"], "gp-update": ["dataset", "gp-fit"], "outcomes": ["dataset"],
             "anticipation-learn": learned[:3], "anticipation-play": learned, "anticipation-online": learned}
    reports = []
    for name in ORDER:
        if name not in names:
            continue
        for dep in needs.get(name, []):
            if not (root / dep / "reference").is_dir():
                raise ValueError(f"job {name} needs {dep}'s reference run: list {dep} in --jobs too")
        rep = kill_test(catalogue[name], root, kills, seed)
        logger.info("%s: %d kills, %d rounds, %s", name, rep.kills, rep.rounds, "ok" if rep.ok else rep.problems[:3])
        reports.append(rep)
    return reports


def add_parser(sub) -> None:
    k = sub.add_parser("kill-test", help="SIGKILL each long job at random moments: files complete, "
                                         "resumed results identical")
    k.add_argument("--kills", type=int, default=20, help="SIGKILLs per job, at least (default 20)")
    k.add_argument("--jobs", nargs="+", default=list(ORDER), metavar="NAME",
                   help="jobs to test (default: all): " + ", ".join(ORDER))
    k.add_argument("--root", type=Path, help="work folder (default: a temporary one, removed after)")
    k.add_argument("--seed", type=int, default=1, help="of the kill delays")
    k.add_argument("--json", type=Path, metavar="PATH")
    k.set_defaults(func=cmd_kill_test)


def cmd_kill_test(args) -> int:
    import tempfile

    from ttbot import atomic_io
    from ttbot.kill_resume import format_reports, to_json

    if args.kills < 1:
        raise ValueError(f"--kills: {args.kills}, needs at least 1")
    with tempfile.TemporaryDirectory(prefix="ttbot-kill-test-") as tmp:
        root = args.root or Path(tmp)
        reports = run_suite(root, args.jobs, args.kills, args.seed)
    print(format_reports(reports))
    if args.json:
        atomic_io.write_json(args.json, to_json(reports))
    return 0 if all(r.ok for r in reports) else 1
