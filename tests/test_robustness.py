"""The exploratory robustness study (``it2fpid explore``) at a small size: its structure, its
table and CSV, the figure, the command line."""

from __future__ import annotations

import csv
import io
import json

import pytest

from it2fpid import MONTECARLO_QUANTITIES, cli, robustness

SMALL = dict(
    n_runs=2,
    budget=40,
    wind_levels=("calm", "light"),
    noise_scales=(0.0, 1.0),
    controllers=("PS-1", "PID"),
    n_waypoints=2,
    hover_time=3.0,
)


@pytest.fixture(scope="module")
def result():
    return robustness.run(**SMALL)


def test_the_study_tunes_then_flies_every_condition(result):
    assert [t["controller"]["name"] for t in result["tuned"]] == ["PS-1", "PID"]
    assert all(t["cost"] <= t["initial_cost"] for t in result["tuned"])
    got = [(c["axis"], c["level"]) for c in result["conditions"]]
    assert got == [("wind", "calm"), ("wind", "light"), ("noise", 1.0), ("jitter", 1.0)]
    jitter = result["conditions"][-1]["noise"]
    assert jitter["position_bias"] == 0.0 and jitter["position"] > 0
    # calm air with exact sensors: every run is the same flight
    calm = result["conditions"][0]["summary"]["PID"]["error"]
    assert calm["std"] == 0.0 and calm["ci"][0] == calm["ci"][1] == calm["mean"]
    json.dumps(result)  # JSON-ready


def test_the_study_is_deterministic(result):
    assert robustness.run(**SMALL) == result


def test_table_rows_csv_and_breakdown(result):
    text = robustness.table(result)
    assert "wind light" in text and "bounded" in text and "PS-1" in text
    rows = list(csv.DictReader(io.StringIO(robustness.to_csv(result))))
    assert len(rows) == len(robustness.rows(result)) == 4 * 2 * len(MONTECARLO_QUANTITIES)
    assert {r["quantity"] for r in rows} >= {"error", "bounded"}
    assert set(robustness.breakdown(result)) == {"PS-1", "PID"}


def test_the_figure_plots_the_summary(result):
    pytest.importorskip("matplotlib")
    from it2fpid import plots

    fig = plots.robustness(result)
    data = fig.it2fpid_data
    assert set(data) == {f"{a}/{n}" for a in ("wind", "noise", "jitter") for n in ("PS-1", "PID")}
    want = result["conditions"][1]["summary"]["PID"]["error"]["mean"]
    assert data["wind/PID"]["mean"][1] == want


@pytest.mark.slow
def test_the_command_writes_json_csv_and_the_figure(tmp_path, capsys):
    argv = ["explore", "--runs", "2", "--budget", "40", "--wind-levels", "calm",
            "--noise-scales", "0.5", "--json", str(tmp_path / "r.json"),
            "--csv", str(tmp_path / "r.csv"), "--out", str(tmp_path)]  # fmt: skip
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "breakdown" in out and (tmp_path / "r.csv").exists()
    assert json.loads((tmp_path / "r.json").read_text())["n_runs"] == 2
    pytest.importorskip("matplotlib")
    assert (tmp_path / "robustness.png").stat().st_size > 0


def test_a_bad_budget_is_one_line_and_status_2(capsys):
    assert cli.main(["explore", "--runs", "2", "--budget", "3"]) == 2
    assert "budget" in capsys.readouterr().err
