"""``ttbot control COMMAND [--lcm-url URL] [--netns NAME]``: an operator command to a running
ttbot-rt on ``TT_CONTROL`` (``control_command_t``): start or stop the launcher, serve one ball now,
reset a safety fault (``TT_FAULT``; ttbot-rt accepts it once the arm is at rest), shut down.

The URL defaults to the project's multicast one (``ttl=0``); ``--netns`` enters a private network
namespace first (``ttbot run --netns`` prints its name), so nothing goes out on the host. Every
command is signed with the key (``ttbot.auth``; ttbot-rt refuses an unsigned SHUTDOWN or RESET).
"""

from __future__ import annotations

import time

COMMANDS = ("start", "stop", "serve", "shutdown", "reset")


def send(command: str, lcm_url: str) -> None:
    import lcm

    from ttbot import auth, msgs

    if command not in COMMANDS:
        raise ValueError(f"unknown command {command!r}; one of {', '.join(COMMANDS)}")
    if lcm_url.startswith("memq://"):
        raise ValueError("memq:// is in-process only; give the udpm:// URL ttbot-rt listens on")
    msg = msgs.control_command_t()
    msg.utime = int(time.time() * 1e6)
    msg.command = getattr(msgs.control_command_t, command.upper())
    auth.publish(lcm.LCM(lcm_url), "TT_CONTROL", msg.encode())  # signed with the key (ttbot key init)


def _cmd_control(args) -> int:
    if args.netns:
        from ttbot import netns

        netns.enter(args.netns)
    send(args.command, args.lcm_url)
    print(f"sent {args.command.upper()} on TT_CONTROL ({args.lcm_url})")
    return 0


def add_parser(sub) -> None:
    from ttbot import netns

    p = sub.add_parser("control", help="send an operator command to a running ttbot-rt (start, stop, serve, shutdown, reset)")
    p.add_argument("command", choices=COMMANDS)
    p.add_argument("--lcm-url", default=netns.UDPM_URL, help=f"default {netns.UDPM_URL}")
    p.add_argument("--netns", metavar="NAME", help="enter this network namespace first (needs root)")
    p.set_defaults(func=_cmd_control)
