"""``ttbot soak``: long runs of ttbot-rt watched from outside (issue 13, part 6).

    run          the soak itself: rallies on the fast clock in a private namespace; memory,
                 drops, NaN, missed deadlines, model swaps (``ttbot soak``)
    monitor      what is counted in every message ttbot-rt publishes
    nonfinite    NaN/Inf in any decoded LCM message
    memory       resident memory of a process and its trend after a warm-up
    swap_models  two valid models of every kind, for the periodic pushes
    realtime     the realtime clock's control task next to a bare timer loop, same time, same
                 machine (``ttbot soak --realtime``)
    commands     the subcommand's options
"""
