"""ttbot-bench's JSON: structure and internal consistency of the figures, never timing thresholds
(timing goals are read off `ttbot bench`, not asserted by tests)."""

import json
import subprocess

import pytest

from ttbot import paths

QUICK = ["ball_free_flight", "wam_fk"]
FIELDS = {"name": str, "unit": str, "mean": float, "p50": float, "p99": float, "max": float,
          "throughput": float, "n": int}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    p = subprocess.run([str(paths.ttbot_bench()), "--only", ",".join(QUICK), "--seconds", "0.2",
                        "--json", str(out)], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    return json.loads(out.read_text()), p.stdout


def test_one_object_per_requested_benchmark_in_order(report):
    data, stdout = report
    assert [b["name"] for b in data["benchmarks"]] == QUICK
    for name in QUICK:
        assert name in stdout  # the human table names them too


def test_fields_and_types(report):
    for b in report[0]["benchmarks"]:
        for field, kind in FIELDS.items():
            assert isinstance(b[field], (int, float) if kind is float else kind), (b["name"], field)
        assert b["unit"] == "us"


def test_figures_are_consistent(report):
    for b in report[0]["benchmarks"]:
        assert b["n"] > 0
        assert 0 < b["p50"] <= b["p99"] <= b["max"], b
        assert 0 < b["mean"] <= b["max"], b
        # Throughput is measured separately (whole phase over calls), so it only agrees with the
        # per-call mean up to the loop's and the clock's overhead.
        assert b["throughput"] == pytest.approx(1e6 / b["mean"], rel=0.2), b


def test_free_flight_touches_nothing(report):
    b = next(b for b in report[0]["benchmarks"] if b["name"] == "ball_free_flight")
    assert b["contacts_per_call"] == 0


def test_unknown_benchmark_is_a_usage_error():
    p = subprocess.run([str(paths.ttbot_bench()), "--only", "no_such_stage"], capture_output=True,
                       text=True, timeout=10)
    assert p.returncode == 2
    assert "no_such_stage" in p.stderr
