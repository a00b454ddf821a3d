"""The dashboard of ``ttbot watch``: a rich renderable of a WatchState, nothing else.

Everything is drawn from the state and the time passed in, so a frame can be rendered into a
recording Console in a test as well as into rich.live.Live in a terminal. The layout fits
120 x 40 characters: a header line, strokes and the last stroke side by side, the loop's tasks,
the models, then the current decision beside the last strike plan.
"""

from __future__ import annotations

import math

from rich import box
from rich.console import Group, RenderableType
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from ttbot import msgs
from ttbot.watch.state import ACTIONS, POSES, SOURCES, WatchState, outcome

WAITING = "waiting for ttbot-rt…"


def _num(x: float, fmt: str = ".3f", unit: str = "") -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:{fmt}}{unit}"


def _yes(b: bool) -> str:
    return "yes" if b else "no"


def _pairs(rows) -> Table:
    """A two-column key / value grid (a panel's body)."""
    g = Table.grid(padding=(0, 2))
    g.add_column(style="bold", no_wrap=True)
    g.add_column()
    for k, v in rows:
        g.add_row(k, v)
    return g


def _side_by_side(left: RenderableType, right: RenderableType) -> Table:
    g = Table.grid(expand=True)
    g.add_column(ratio=1)
    g.add_column(ratio=1)
    g.add_row(left, right)
    return g


def header(state: WatchState, now: float, url: str, stale_after_s: float, ended: bool) -> Text:
    status = state.status(now, stale_after_s)
    t = Text("ttbot watch  ", style="bold")
    t.append(url, style="dim")
    t.append("  ")
    if ended:
        t.append("● ENDED (end of the log)", style="bold yellow")
    elif status == "waiting":
        t.append(f"● {WAITING}", style="bold yellow")
    elif status == "stale":
        t.append(f"● STALE: no message for {state.age(now):.1f} s", style="bold red")
    else:
        t.append("● live", style="bold green")
    if status != "waiting":
        t.append(f"  last message {state.age(now):.1f} s ago  {state.messages} messages")
    if state.undecodable:
        t.append(f"  {state.undecodable} undecodable", style="red")
    if state.restarts:
        t.append(f"  (ttbot-rt restarted {state.restarts}×: counting anew)", style="yellow")
    return t


def strokes_panel(state: WatchState) -> Panel:
    lo, hi = state.success_ci95
    rate = (f"{100 * state.success_rate:.1f} %  95 % CI [{100 * lo:.1f}, {100 * hi:.1f}] %"
            if state.strokes else "—")
    return Panel(_pairs([
        ("strokes", str(state.strokes)),
        ("returned", str(state.returned)),
        ("success", rate),
        ("hit", str(state.hits)),
        ("mean reward", f"{_num(state.mean_reward)} ({state.rewards} strokes with a reward)"),
    ]), title="Strokes (TT_STROKE_RESULT)", title_align="left")


def last_stroke_panel(state: WatchState) -> Panel:
    r = state.last_stroke
    if r is None:
        body: RenderableType = Text("no stroke yet", style="dim")
    else:
        word = outcome(r)
        reward = (f"R {r.reward:.3f}  R_p {r.reward_pos:.3f}  R_v {r.reward_vel:.3f}  n {r.reward_samples}"
                  if r.reward_valid else "— (no plan for this ball)")
        body = _pairs([
            ("flight", f"{r.flight_id} (truth {r.truth_flight_id})  at {r.utime * 1e-6:.3f} s"),
            ("outcome", Text(word, style="green" if word == "returned" else "red")),
            ("landing", f"({r.landing[0]:.2f}, {r.landing[1]:.2f}) m" if r.landed else "did not land"),
            ("min distance", f"{r.min_distance:.3f} m"),
            ("reward", reward),
            ("truth reward", f"R {r.truth_reward:.3f}  R_p {r.truth_reward_pos:.3f}  R_v {r.truth_reward_vel:.3f}"),
        ])
    return Panel(body, title="Last stroke", title_align="left")


def loop_panel(state: WatchState) -> Panel:
    m = state.loop
    if m is None:
        return Panel(Text("no TT_LOOP_STATS yet", style="dim"), title="Loop (TT_LOOP_STATS)", title_align="left")
    t = Table(box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False, expand=True)
    for col in ("task", "rate [Hz]", "measured [Hz]", "wall [Hz]", "ticks", "p99 err [ms]", "max err [ms]",
                "exec max [ms]", "missed"):
        t.add_column(col, justify="left" if col == "task" else "right", no_wrap=True)
    for row in state.tasks:
        t.add_row(row.name, f"{row.rate_hz:.1f}", _num(row.sim_rate_hz, ".1f"), _num(row.wall_rate_hz, ".1f"),
                  str(row.ticks), f"{row.p99_ms:.3f}", f"{row.max_ms:.3f}", f"{row.exec_max_ms:.3f}",
                  Text(str(row.missed), style="red" if row.missed else ""))
    clock = "fast" if m.clock_mode == msgs.loop_stats_t.CLOCK_MODE_FAST else "realtime"
    caption = (f"clock {clock}  sim {m.sim_time_s:.2f} s  wall {m.wall_time_s:.2f} s  "
               f"x{_num(state.realtime_factor, '.2f')} realtime  dropped messages {m.dropped_messages}  "
               "(measured: ticks per simulated second)")
    return Panel(Group(t, Text(caption, style="dim")), title="Loop (TT_LOOP_STATS)", title_align="left")


def models_panel(state: WatchState) -> Panel:
    t = Table(box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False, expand=True)
    for col in ("model", "received", "refused", "answers ok/refused", "last answer", "version", "in use"):
        t.add_column(col, justify="left" if col in ("model", "last answer") else "right", no_wrap=True)
    refusals = []
    for kind in sorted(state.models):
        row = state.models[kind]
        s = row.last
        answer = (Text("—", style="dim") if s is None else
                  Text("accepted", style="green") if s.accepted else Text("refused", style="red"))
        t.add_row(row.name, str(row.received), str(row.refused),
                  f"{row.accepted_answers}/{row.refused_answers}", answer,
                  "—" if s is None else str(s.version), "—" if row.in_use is None else str(row.in_use))
        if s is not None and not s.accepted:
            refusals.append(Text(f"{row.name} refused: {s.reason}", style="red"))
    # Reasons below the table, not in a column: they are long and must be read whole.
    note = Text("received, refused: on TT_MODEL_<KIND> (TT_LOOP_STATS); answers: TT_MODEL_STATUS; "
                "in use 0: loaded at start", style="dim")
    return Panel(Group(t, *refusals, note), title="Models (TT_MODEL_STATUS)", title_align="left")


def decision_panel(state: WatchState) -> Panel:
    d = state.decision
    if d is None:
        body: RenderableType = Text("no decision yet", style="dim")
    else:
        c = state.chosen
        chosen = (f"{ACTIONS.get(c.action, c.action)} (flight {c.flight_id}, at {c.utime * 1e-6:.3f} s)"
                  if c is not None else "—")
        body = _pairs([
            ("flight", f"{d.flight_id}  at {d.utime * 1e-6:.3f} s  from {SOURCES.get(d.step_source, d.step_source)}"),
            ("action", f"{ACTIONS.get(d.action, d.action)}  applied {_yes(d.applied)}  explore {_yes(d.explore)}"),
            ("chosen pose", chosen),
            ("policy version", str(d.policy_version)),
        ])
    return Panel(body, title="Decision (TT_DECISION)", title_align="left")


def plan_panel(state: WatchState) -> Panel:
    p = state.plan
    if p is None:
        body: RenderableType = Text("no strike plan yet", style="dim")
    else:
        selector = (f"learned  mu {p.selector_mu:.3f}  c {p.selector_confidence:.2f}  "
                    f"var {p.selector_var:.3f}  draw {p.selector_draw:.3f}" if p.learned_selector
                    else "virtual hitting plane")
        ok = f"feasible {_yes(p.feasible)}  safe {_yes(p.safe)}" + (f"  ({p.reason})" if p.reason else "")
        body = _pairs([
            ("plan", f"{p.plan_id}  flight {p.flight_id}  pose {POSES.get(p.preparation_pose, p.preparation_pose)}"),
            ("hit", f"at {p.hit_utime * 1e-6:.3f} s  p ({p.hit_pos[0]:.2f}, {p.hit_pos[1]:.2f}, {p.hit_pos[2]:.2f}) m"),
            ("checks", ok),
            ("selector", selector),
        ])
    return Panel(body, title="Last strike plan (TT_STRIKE_PLAN)", title_align="left")


def render(state: WatchState, now: float, url: str, stale_after_s: float = 3.0, ended: bool = False) -> RenderableType:
    """One frame: a header, then the panels (only the header and a hint before any message)."""
    top = header(state, now, url, stale_after_s, ended)
    if state.last_message_at is None:
        hint = Text(f"{WAITING}\nNo message yet on {url}. Is ttbot-rt running with this LCM URL, in this "
                    f"network namespace (ttbot run --netns prints its name; ttbot watch --netns NAME)?")
        return Group(top, Panel(hint, title="ttbot-rt", title_align="left"))
    return Group(top, _side_by_side(strokes_panel(state), last_stroke_panel(state)), loop_panel(state),
                 models_panel(state), _side_by_side(decision_panel(state), plan_panel(state)))
