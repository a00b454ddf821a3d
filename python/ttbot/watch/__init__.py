"""``ttbot watch``: a terminal dashboard of a running ttbot-rt, without a display.

It listens on the LCM URL (udpm, as ``ttbot run --netns`` publishes; or a ``file://`` log) and
shows the strokes and their success rate with its 95 % Wilson interval, the last stroke's
outcome and reward, the loop's tasks (rates, p99, missed), the models and ttbot-rt's answers,
and the current decision beside the last strike plan. Three parts:

    state.py  WatchState: counters and latest messages, fed decoded messages (no terminal, no LCM)
    view.py   render(state, now, ...): the rich renderable of one frame
    loop.py   watch(options): LCM subscription, handle_timeout, rich.live.Live at a fixed refresh
    commands.py  the `ttbot watch` subcommand (imports nothing heavy: every ttbot command builds it)
"""
