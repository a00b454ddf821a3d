"""The command line's edges: an error the user can fix is one line on stderr with exit status 2,
and its traceback too with --debug; messages (logging) go to stderr, results to stdout; every
sweep command hands --scheduler to the executor."""

import pytest

from ttbot import cli, executor


def test_a_user_error_is_one_line_and_keeps_its_traceback_under_debug(tmp_path, capsys):
    missing = tmp_path / "none.lcmlog"
    assert cli.main(["log", "info", str(missing)]) == 2
    out, err = capsys.readouterr()
    assert err == f"ttbot: error: {missing}: no such LCM log\n" and out == ""

    assert cli.main(["--debug", "log", "info", str(missing)]) == 2
    err = capsys.readouterr().err
    assert "Traceback (most recent call last)" in err and "FileNotFoundError" in err
    assert err.count("ttbot: error:") == 1


def test_debug_shows_debug_messages_and_info_is_the_default(capsys):
    import logging

    for argv, shown in ((["config", "path"], False), (["--debug", "config", "path"], True)):
        assert cli.main(argv) == 0
        logging.getLogger("ttbot.test").debug("a debug message")
        logging.getLogger("ttbot.test").info("an info message")
        out, err = capsys.readouterr()
        assert out.strip().endswith("default.yaml")  # the result, on stdout
        assert "an info message" in err and ("a debug message" in err) == shown


class _Reached(Exception):
    pass


@pytest.mark.parametrize("command", [["eval", "launcher"], ["eval", "launcher", "--matrix"], ["eval", "reaction-curve"],
                                     ["eval", "perception"], ["rallies"], ["dataset", "build", "--out", "{tmp}/d"]])
def test_every_sweep_hands_its_scheduler_to_the_executor(command, tmp_path, monkeypatch):
    reached = []

    def fake_dask(address):  # stands in for a cluster: records the address, stops the command
        reached.append(address)
        raise _Reached

    monkeypatch.setattr(executor, "DaskExecutor", fake_dask)
    argv = [c.format(tmp=tmp_path) for c in command] + ["--scheduler", "tcp://10.0.0.1:8786"]
    with pytest.raises(_Reached):
        cli.main(argv)
    assert reached == ["tcp://10.0.0.1:8786"]
