"""Tables: ``to_frame`` of the results of reproduce,
sweep, calibrate and of a flight's step events, with units in the column names and the rest
in ``attrs``; the CLI's ``--csv`` / ``--parquet``."""

from __future__ import annotations

import copy
import math
import subprocess
import sys

import pytest

import it2fpid
from it2fpid import cli, table
from it2fpid.table import to_frame

pd = pytest.importorskip("pandas")


def _same(value, cell):
    """A cell holds the result's value: None as NaN, numbers exactly."""
    if value is None:
        return cell is None or (isinstance(cell, float) and math.isnan(cell))
    return cell == value


@pytest.fixture(scope="module")
def reproduced():
    return it2fpid.reproduce()


@pytest.fixture(scope="module")
def swept():
    return it2fpid.sweep(kp=[0.15, 1.0], kd=[0.2], ka=[8.0, 4.0], kb=[1.0])


def test_reproduce_gives_one_row_per_setting_with_units(reproduced):
    before = copy.deepcopy(reproduced)
    df = to_frame(reproduced)
    assert reproduced == before  # not modified
    assert list(df.index) == ["PS-1", "PS-2", "PS-3"] and df.index.name == "setting"
    kind = reproduced["PS-1"]["error_kind"]
    error = f"error [{'m^2' if kind == 'mse' else 'm'}]"
    columns = ["kp [1/m]", "kd [s/m]", "ka [m/s]", "kb [m/s^2]", "mse [m^2]", error]
    columns += ["overshoot [m]", "rise_time [s]", "settling_time [s]", "flight_time [s]"]
    for col in columns:
        assert col in df.columns, col
        assert df[col].dtype == "float64", col
        assert df.attrs["units"][col] == col.split("[")[1][:-1]
    for name, row in reproduced.items():
        for key in ["mse", "overshoot", "rise_time", "settling_time", "flight_time"]:
            assert _same(row[key], df.loc[name, f"{key} [{table.UNITS[key]}]"]), key
        assert _same(row["error"], df.loc[name, error])
        assert df.loc[name, "stable"] == row["stable"]
        assert df.loc[name, "metric"] == row["metric"]
        for key, rel in row["relative_error"].items():
            assert _same(rel, df.loc[name, f"{key} / paper - 1"]), key
    # PS-1's settling time has no printed value: no ratio, NaN
    assert math.isnan(df.loc["PS-1", "settling_time / paper - 1"])
    assert df.attrs["kind"] == "reproduce"
    assert df.attrs["definitions"] == reproduced["PS-1"]["definitions"]
    assert df.attrs["paper"] == it2fpid.PAPER_TABLE_II
    df.attrs["definitions"]["band"] = 0.5  # the frame shares nothing with the result
    assert reproduced == before


def test_reproduce_with_flights_gives_the_same_table(reproduced):
    pair = it2fpid.reproduce(return_flights=True)
    pd.testing.assert_frame_equal(to_frame(pair), to_frame(reproduced))


def test_the_error_column_has_the_unit_of_its_kind():
    for metric, unit in [("all/mse/10-90/step", "m^2"), ("all/mae/10-90/step", "m")]:
        df = to_frame(it2fpid.reproduce(metrics=metric))
        assert f"error [{unit}]" in df.columns and "error_kind" in df.columns


def test_sweep_gives_one_row_per_gain_set(swept):
    df = to_frame(swept)
    rows = swept["rows"]
    assert len(df) == swept["n_gain_sets"] == len(rows) == 4
    assert df.index.name == "gain_set"
    unit = {"mse": "m^2"}.get(swept["definitions"]["error"], "m")
    for i, row in enumerate(rows):
        for g, u in [("kp", "1/m"), ("kd", "s/m"), ("ka", "m/s"), ("kb", "m/s^2")]:
            assert df.loc[i, f"{g} [{u}]"] == row[g]
        for s in it2fpid.PAPER_SETTINGS:
            assert _same(row[s]["error"], df.loc[i, f"{s} error [{unit}]"])
            assert _same(row[s]["rise_time"], df.loc[i, f"{s} rise_time [s]"])
            assert _same(row[s]["settling_time"], df.loc[i, f"{s} settling_time [s]"])
            assert df.loc[i, f"{s} stable"] == row[s]["stable"]
        assert [bool(df.loc[i, c]) for c in swept["claims"]] == row["claims"]
        assert df.loc[i, "failure"] is None
    assert df.attrs["kind"] == "sweep"
    assert df.attrs["fractions"] == swept["fractions"]
    assert df.attrs["n_gain_sets"] == 4 and "rows" not in df.attrs


def test_a_failed_gain_set_is_a_row_of_nan_with_its_failure(swept):
    result = copy.deepcopy(swept)
    failed = {"kp": 9.0, "kd": 0.2, "ka": 8.0, "kb": 1.0, "error": "diverged at t = 3 s"}
    result["rows"].append({**failed, "claims": [False] * 7})
    df = to_frame(result)
    assert df.loc[4, "failure"] == "diverged at t = 3 s"
    assert math.isnan(df.loc[4, "PS-2 rise_time [s]"])
    assert not df.loc[4, swept["claims"]].any()


@pytest.mark.slow
def test_calibrate_gives_its_table_ii():
    c = it2fpid.calibrate(budget=8, seed=0, chains=1, robustness_samples=2)
    df = to_frame(c)
    assert list(df.index) == list(c["table"]) == ["PS-1", "PS-2", "PS-3"]
    for s, row in c["table"].items():
        assert _same(row["overshoot"], df.loc[s, "overshoot [m]"])
        assert _same(row["settling_time"], df.loc[s, "settling_time [s]"])
        for key in ["error", "overshoot", "rise_time", "settling_time"]:
            assert _same(c["relative_error"].get(f"{s} {key}"), df.loc[s, f"{key} / paper - 1"])
    assert df.attrs["kind"] == "calibrate"
    assert df.attrs["setup"] == c["setup"] and df.attrs["objective"] == c["objective"]
    assert df.attrs["robustness"] == c["robustness"]


def test_the_steps_of_a_flight_give_one_row_per_event():
    f = it2fpid.fly(0.5, 0.5)
    steps = f["metrics"]["steps"]
    df = to_frame(steps)
    assert len(df) == len(steps) > 0 and df.index.name == "event"
    assert list(df.columns) == [
        "axis", "t0 [s]", "delta [m]", "overshoot [m]", "rise_time [s]", "settling_time [s]",
        "crossings", "residual [m]", "offset [m]", "growth",
    ]  # fmt: skip
    for i, e in enumerate(steps):
        assert df.loc[i, "axis"] == e["axis"] and df.loc[i, "crossings"] == e["crossings"]
        assert _same(e["rise_time"], df.loc[i, "rise_time [s]"])
        assert _same(e["growth"], df.loc[i, "growth"])
    with_summary = to_frame(f["metrics"])
    pd.testing.assert_frame_equal(with_summary, df, check_flags=False)
    assert with_summary.attrs["mse"] == f["metrics"]["mse"]
    assert with_summary.attrs["definitions"] == f["metrics"]["definitions"]
    assert "steps" not in with_summary.attrs
    assert len(to_frame([])) == 0


@pytest.mark.parametrize("bad", [{}, {"a": 1}, 3.0, "PS-1", [1, 2], {"PS-1": {"mse": 1.0}}])
def test_anything_else_is_a_type_error(bad):
    with pytest.raises(TypeError, match="result must be what reproduce"):
        to_frame(bad)


def test_a_new_kind_is_one_function(monkeypatch):
    monkeypatch.setattr(table, "_KINDS", list(table._KINDS))

    @table._kind("monte_carlo", lambda r: isinstance(r, dict) and "samples" in r)
    def _mc(result):
        return table._frame(
            [("mse", "mse", "m^2", result["samples"])], [0, 1], "sample", {"seed": 1}
        )

    df = to_frame({"samples": [0.5, None]})
    assert df.attrs["kind"] == "monte_carlo" and df.attrs["units"] == {"mse [m^2]": "m^2"}
    assert df["mse [m^2]"].iloc[0] == 0.5 and math.isnan(df["mse [m^2]"].iloc[1])


def test_without_pandas_an_import_error_names_the_extra(monkeypatch, reproduced):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match=r"pip install 'it2fpid\[table\]'"):
        to_frame(reproduced)


def test_importing_it2fpid_does_not_import_pandas():
    code = "import sys, it2fpid, it2fpid.table; print('pandas' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --- the command line ----------------------------------------------------------------------
SMALL_SWEEP = ["sweep", "--kp", "1", "--kd", "0.2", "--ka", "8", "4", "--kb", "1"]


def test_reproduce_writes_the_same_table_as_csv(tmp_path, capsys, reproduced):
    path = tmp_path / "sub" / "table2.csv"
    assert cli.main(["reproduce", "--csv", str(path)]) == 0
    assert f"wrote {path}" in capsys.readouterr().out
    back = pd.read_csv(path, index_col="setting")
    df = to_frame(reproduced)
    assert list(back.columns) == list(df.columns)
    numbers = [c for c in df.columns if df[c].dtype == "float64"]
    pd.testing.assert_frame_equal(back[numbers], df[numbers])  # floats read back exactly
    assert sorted(p.name for p in path.parent.iterdir()) == ["table2.csv"]


def test_sweep_writes_csv(tmp_path):
    path = tmp_path / "sweep.csv"
    assert cli.main([*SMALL_SWEEP, "--csv", str(path)]) == 0
    back = pd.read_csv(path, index_col="gain_set")
    assert len(back) == 2 and list(back["ka [m/s]"]) == [8.0, 4.0]
    assert "PS-2 settling_time [s]" in back.columns


def test_parquet_keeps_the_attrs(tmp_path):
    pytest.importorskip("pyarrow")
    if tuple(int(x) for x in pd.__version__.split(".")[:2]) < (2, 1):
        pytest.skip("pandas < 2.1 does not write attrs to Parquet")
    path = tmp_path / "sweep.parquet"
    assert cli.main([*SMALL_SWEEP, "--parquet", str(path)]) == 0
    back = pd.read_parquet(path)
    assert back.attrs["kind"] == "sweep" and back.attrs["n_gain_sets"] == 2
    assert back.attrs["units"]["kp [1/m]"] == "1/m"


def test_parquet_without_pyarrow_is_a_usage_error_before_any_work(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    path = tmp_path / "t.parquet"
    assert cli.main(["reproduce", "--parquet", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == ""  # nothing flown
    assert err.startswith(f"it2fpid reproduce: --parquet {path}: needs pyarrow (pip install")
    assert len(err.strip().splitlines()) == 1
    assert not path.exists()


def test_csv_without_pandas_is_a_usage_error_naming_the_extra(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    assert cli.main([*SMALL_SWEEP, "--csv", str(tmp_path / "t.csv")]) == 2
    err = capsys.readouterr().err
    assert "--csv" in err and "it2fpid[table]" in err and len(err.strip().splitlines()) == 1


def test_csv_to_a_folder_is_a_usage_error(tmp_path, capsys):
    assert cli.main(["reproduce", "--csv", str(tmp_path)]) == 2
    assert "--csv" in capsys.readouterr().err


def test_a_failed_write_is_exit_1_and_leaves_no_file(tmp_path, capsys, monkeypatch):
    from it2fpid import io

    def fail(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io.os, "replace", fail)
    path = tmp_path / "t.csv"
    assert cli.main(["reproduce", "--csv", str(path)]) == 1
    err = capsys.readouterr().err
    assert err.strip() == f"it2fpid reproduce: --csv {path}: cannot write (No space left on device)"
    assert not list(tmp_path.iterdir())
