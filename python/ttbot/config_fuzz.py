"""``ttbot config fuzz [--n 10000] [--seed S] [--jobs N] [--keep DIR] [--json PATH]``: mutated
configs against ttbot-rt's loader and checks.

Each mutant is the default config (``ttbot-rt --print-config``, with ``lcm.url: memq://`` so that
no check opens a socket) with one fault: a wrong type, a huge, negative or non-finite number,
deep nesting, an unknown, empty or duplicate key, a list of the wrong length, bytes that are not
UTF-8. ``ttbot-rt --config FILE --check-config`` loads it as a run would (the System built) and
must either accept it (exit 0) or refuse it with exit status 2 and a message that names the key
the mutation touched. Anything else — another status, a signal, a timeout, or a refusal that
does not name the key — is a failure; its file is kept (``--keep``) to reproduce it.

The mutants are a function of ``--seed`` and their index only, so a failure reproduces alone.
"""

from __future__ import annotations

import json
import random
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple


#: Kinds of mutation, each about equally likely.
KINDS = ("wrong_type", "huge", "negative", "non_finite", "deep_nesting", "unknown_key", "list_length",
         "empty_key", "duplicate_key", "non_utf8", "not_a_mapping", "nearby")

_HUGE = ("1.0e+308", "-1.0e+308", "1e30", "9223372036854775807", "9223372036854775808",
         "-9223372036854775809", "1" + "0" * 100, "4294967296", "2147483648")
_NON_FINITE = (".nan", ".inf", "-.inf", ".NaN", "-.Inf")
_WRONG = ("'text'", "[1, 2]", "{x: 1}", "true", "~", "''", "[]", "{}", "0x7fffffffffffffff", "!!binary aGVsbG8=")
_BAD_BYTES = (b"\xff", b"\xfe\xff", b"\xc3(", b"\xed\xa0\x80", b"\x80\x80", b"\xf8\x88\x80\x80\x80")
_TOKEN = "FUZZTOKEN"


@dataclass
class Mutant:
    index: int
    kind: str
    key: str  # the dotted path the mutation touched, as the loader prints it
    expect: List[List[str]]  # a refusal must contain every string of one of these
    text: bytes


@dataclass
class Outcome:
    index: int
    kind: str
    key: str
    returncode: Optional[int]
    ok: bool
    stderr: str = ""
    file: str = ""


@dataclass
class Report:
    n: int
    seed: int
    accepted: int = 0
    refused: int = 0
    failures: List[Outcome] = field(default_factory=list)
    by_kind: Dict[str, Dict[str, int]] = field(default_factory=dict)


def base_config(rt: Path) -> Dict[str, Any]:
    """The defaults as ttbot-rt prints them, on an in-process wire."""
    import yaml  # here: the parser of every ttbot command imports this module

    text = subprocess.run([str(rt), "--print-config"], check=True, capture_output=True, text=True).stdout
    cfg = yaml.safe_load(text)
    cfg["lcm"]["url"] = "memq://"
    return cfg


# --- the tree's places: (path as the loader prints it, parent container, key or index) ---

def _places(node: Any, path: str = "") -> List[Tuple[str, Any, Any]]:
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            p = f"{path}.{k}" if path else str(k)
            out.append((p, node, k))
            out += _places(v, p)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            if isinstance(v, (dict, list)):
                out += _places(v, f"{path}[{i}]")
    return out


def _mappings(node: Any, path: str = "") -> List[Tuple[str, dict]]:
    out = []
    if isinstance(node, dict):
        out.append((path, node))
        for k, v in node.items():
            out += _mappings(v, f"{path}.{k}" if path else str(k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += _mappings(v, f"{path}[{i}]")
    return out


def _name(path: str) -> str:
    """The key's own name: the last component, without list indices."""
    last = path.rsplit(".", 1)[-1]
    return last.split("[", 1)[0]


def _naming(path: str) -> List[List[str]]:
    """What names the key at `path`: its whole path (a field's own error), or its struct's path
    and its name (the struct's Check(), e.g. "world.launcher: speed_spread exceeds speed_mean")."""
    parent = path.rsplit(".", 1)[0] if "." in path else ""
    return [[path], [parent, _name(path)]] if parent else [[path]]


def _dump(cfg: Any) -> str:
    import yaml

    return yaml.safe_dump(cfg, sort_keys=False, default_flow_style=None, allow_unicode=True, width=10 ** 6)


def _with_token(cfg: Dict[str, Any], parent: Any, key: Any, replacement: str) -> bytes:
    """The config with parent[key] replaced by YAML text `replacement` (spliced in after dumping)."""
    old = parent[key]
    parent[key] = _TOKEN
    text = _dump(cfg)
    parent[key] = old
    return text.replace(_TOKEN, replacement, 1).encode()


def _line_of(text: bytes, needle: bytes) -> int:
    return text[:text.find(needle)].count(b"\n") + 1 if needle in text else 0


def _deep(rng: random.Random) -> str:
    # Below yaml-cpp's depth guard the loader sees a list or mapping where a value belongs; above
    # it the parser refuses it.
    depth = rng.choice((8, 64, 500, 1000, 3000, 20000))
    return ("[" * depth + "1" + "]" * depth) if rng.random() < 0.5 else ("{a: " * depth + "1" + "}" * depth)


def make_mutant(base: Dict[str, Any], seed: int, index: int) -> Mutant:
    rng = random.Random(f"{seed}:{index}")
    cfg = json.loads(json.dumps(base))  # a deep copy (the config is plain data)
    kind = KINDS[index % len(KINDS)] if index < len(KINDS) else rng.choice(KINDS)
    places = _places(cfg)
    leaves = [p for p in places if not isinstance(p[1][p[2]], dict)]
    numbers = [p for p in leaves if isinstance(p[1][p[2]], (int, float)) and not isinstance(p[1][p[2]], bool)]
    lists = [p for p in leaves if isinstance(p[1][p[2]], list)]
    path, parent, key = rng.choice(numbers if kind in ("huge", "negative", "non_finite", "nearby") else
                                   lists if kind == "list_length" else places)
    expect = _naming(path)

    if kind == "wrong_type":
        text = _with_token(cfg, parent, key, rng.choice(_WRONG))
    elif kind == "huge":
        text = _with_token(cfg, parent, key, rng.choice(_HUGE))
    elif kind == "negative":
        v = parent[key]
        text = _with_token(cfg, parent, key, repr(-abs(v) - rng.choice((1, 1e-9, 1e6))))
    elif kind == "nearby":  # a value a little off its default: mostly accepted, so the System is built
        v = parent[key]
        text = _with_token(cfg, parent, key, repr(v + rng.choice((-1, 1)) if isinstance(v, int) else
                                                  v * (1 + rng.uniform(-0.2, 0.2)) + rng.uniform(-1e-3, 1e-3)))
    elif kind == "non_finite":
        text = _with_token(cfg, parent, key, rng.choice(_NON_FINITE))
    elif kind == "deep_nesting":
        text = _with_token(cfg, parent, key, _deep(rng))
        expect.append([f"line {_line_of(text, b'[[') or _line_of(text, b'{a:')}"])
    elif kind == "list_length":
        v = list(parent[key])
        if v and rng.random() < 0.5:
            v.pop(rng.randrange(len(v)))
        else:
            v.insert(rng.randrange(len(v) + 1), v[0] if v else 0)
        parent[key] = v
        text = _dump(cfg).encode()
    elif kind in ("unknown_key", "empty_key"):
        where, mapping = rng.choice(_mappings(cfg))
        new = f"zz_unknown_{index}" if kind == "unknown_key" else ""
        mapping[new] = rng.choice((1, "x", [1], {"a": 1}))
        text = _dump(cfg).encode()
        path = f"{where}.{new}" if where else new
        expect = _naming(path) if new else [[f"{where or '<root>'}: an empty key"]]
    elif kind == "duplicate_key":
        # A key line repeated with its own indentation (PyYAML cannot dump one).
        lines = _dump(cfg).splitlines(keepends=True)
        keyed = [i for i, ln in enumerate(lines) if ":" in ln and not ln.lstrip().startswith("-")]
        i = rng.choice(keyed)
        lines.insert(i + 1, lines[i])
        text = "".join(lines).encode()
        name = lines[i].strip().split(":", 1)[0].lstrip("- ")
        path, expect = name, [[name]]
    elif kind == "non_utf8":
        # Bad bytes in the first line that holds the key's name: inside the name (the key becomes
        # one no field has, and the refusal must print it: both its pieces), or after its value.
        text = _dump(cfg).encode()
        name = _name(path).encode()
        at = text.find(name + b":")
        bad = rng.choice(_BAD_BYTES)
        if at < 0:
            at = 0
        line = text[:at].count(b"\n") + 1
        if rng.random() < 0.5 and len(name) > 1:
            k = rng.randrange(1, len(name))
            text = text[:at + k] + bad + text[at + k:]
            expect = [[name[:k].decode(), name[k:].decode()]]
        else:
            end = text.find(b"\n", at)
            text = text[:end] + bad + text[end:]
            expect = [[name.decode()]]
        path = f"{path} (line {line})"
        # A syntax error: yaml-cpp names the line where it noticed, from this one to the next key
        # of the same or an outer level.
        lines = text.split(b"\n")
        indent = len(lines[line - 1]) - len(lines[line - 1].lstrip())
        end = line
        while end < len(lines) and (lines[end].lstrip().startswith(b"-") or
                                    len(lines[end]) - len(lines[end].lstrip()) > indent):
            end += 1
        expect += [[f"line {n}"] for n in range(line, end + 2)]
    else:  # not_a_mapping: a section, or the whole document, of another shape
        if rng.random() < 0.2:
            text = rng.choice((b"[1, 2, 3]\n", b"just text\n", b"- a\n- b\n", b"42\n"))
            path, expect = "<root>", [["<root>"]]
        else:
            sections = [p for p in places if isinstance(p[1][p[2]], dict)]
            path, parent, key = rng.choice(sections)
            text = _with_token(cfg, parent, key, rng.choice(("[1, 2]", "7", "'text'", "[{a: 1}]")))
            expect = _naming(path)
    return Mutant(index=index, kind=kind, key=path, expect=expect, text=text)


def check(rt: Path, m: Mutant, workdir: Path, timeout: float = 120.0) -> Outcome:
    f = workdir / f"mutant_{m.index}.yaml"
    f.write_bytes(m.text)
    try:
        # cwd: MuJoCo writes MUJOCO_LOG.TXT where it runs when a mutant's arm is singular.
        p = subprocess.run([str(rt), "--config", str(f), "--check-config"], capture_output=True, timeout=timeout,
                           cwd=workdir)
        rc: Optional[int] = p.returncode
        err = p.stderr.decode("utf-8", errors="replace")
    except subprocess.TimeoutExpired:
        rc, err = None, f"timed out after {timeout:g} s"
    ok = rc == 0 or (rc == 2 and any(all(s in err for s in alt) for alt in m.expect))
    f.unlink()
    return Outcome(index=m.index, kind=m.kind, key=m.key, returncode=rc, ok=ok, stderr=err[-2000:])


def fuzz_configs(rt: Path, n: int, seed: int, jobs: int = 2, keep: Optional[Path] = None) -> Report:
    base = base_config(rt)
    report = Report(n=n, seed=seed)
    with tempfile.TemporaryDirectory(prefix="ttbot-config-fuzz-") as tmp, ThreadPoolExecutor(max(1, jobs)) as pool:
        work = Path(tmp)
        outcomes = pool.map(lambda i: (check(rt, make_mutant(base, seed, i), work)), range(n))
        for o in outcomes:
            k = report.by_kind.setdefault(o.kind, {"accepted": 0, "refused": 0, "failed": 0})
            if not o.ok:
                k["failed"] += 1
                if keep is not None:
                    keep.mkdir(parents=True, exist_ok=True)
                    o.file = str(keep / f"mutant_{o.index}.yaml")
                    Path(o.file).write_bytes(make_mutant(base, seed, o.index).text)
                report.failures.append(o)
            elif o.returncode == 0:
                k["accepted"] += 1
                report.accepted += 1
            else:
                k["refused"] += 1
                report.refused += 1
    return report


def format_report(r: Report) -> str:
    lines = [f"{r.n} mutated configs (seed {r.seed}): {r.accepted} accepted (exit 0), {r.refused} refused naming "
             f"the key (exit 2), {len(r.failures)} failures"]
    for kind in KINDS:
        k = r.by_kind.get(kind)
        if k:
            lines.append(f"  {kind:<15} accepted {k['accepted']:>6}  refused {k['refused']:>6}  failed {k['failed']:>4}")
    for o in r.failures[:20]:
        last = o.stderr.strip().splitlines()[-1] if o.stderr.strip() else ""
        lines.append(f"  FAIL #{o.index} {o.kind} {o.key}: exit {o.returncode}: {last[:200]}")
    return "\n".join(lines)


def _cmd_config_fuzz(args) -> int:
    from ttbot import paths

    rt = Path(args.rt) if args.rt else paths.ttbot_rt()
    r = fuzz_configs(rt, args.n, args.seed, args.jobs, args.keep)
    print(format_report(r))
    if args.json:
        from ttbot import atomic_io

        atomic_io.write_json(args.json, asdict(r))
    return 1 if r.failures else 0


def add_parser(config_sub) -> None:
    p = config_sub.add_parser("fuzz", help="mutated configs: each must run or exit 2 naming the key")
    p.add_argument("--n", type=int, default=10_000, help="mutants (default 10^4)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--jobs", type=int, default=2, help="checks at a time (default 2)")
    p.add_argument("--keep", type=Path, metavar="DIR", help="write each failing mutant into DIR")
    p.add_argument("--json", type=Path, metavar="PATH")
    p.add_argument("--rt", type=Path, metavar="BINARY", help="the ttbot-rt to check (default: the package's)")
    p.set_defaults(func=_cmd_config_fuzz)
