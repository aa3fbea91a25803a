"""Save and load: ``to_dict`` / ``from_dict`` of every
class are plain JSON, hold the memory, and continue bit-identically, also in a new process;
``save`` / ``load`` write and read versioned JSON files atomically; every bad file or dict is a
ValueError naming the field."""

from __future__ import annotations

import copy
import inspect
import json
import math
import os
import pickle
import stat
import subprocess
import sys

import numpy as np
import pytest

import it2fpid
from it2fpid import io

# a short schedule of inputs, applied to a controller before saving and after loading
INPUTS = [(1.0, 0.0, 0.01), (0.8, -0.3, 0.01), (0.25, -0.7, 0.02), (-0.1, 0.4, 0.01)]
ROTOR_COMMANDS = [[600.0, 560.0, 590.0, 575.0, 610.0, 550.0], [500.0] * 6, [700, 650] * 3]


def _fpid() -> it2fpid.FuzzyPID:
    return it2fpid.FuzzyPID(
        0.3, 0.7, 1.1, 0.2, 8.0, 1.3, integral_limit=0.75, derivative_filter=0.05
    )


def _pid() -> it2fpid.PID:
    return it2fpid.PID(2.0, 0.3, 0.1, derivative_filter=0.03)


def _tricopter() -> it2fpid.Tricopter:
    t = it2fpid.Tricopter(mass=1.7, linear_drag=0.05)
    for w in ROTOR_COMMANDS:
        t.step(w, 0.003)
    return t


def _stepped(c):
    for e, de, dt in INPUTS:
        c.step(e, de, dt)
    return c


OBJECTS = {
    "FuzzySystem": lambda: it2fpid.FuzzySystem(
        [[-1, -0.5, 0], [-0.5, 0, 0.5], [0, 0.5, 1]], 0.4, 0.9, cores1=[-1, 0.1, 1]
    ),
    "FuzzyPID": lambda: _stepped(_fpid()),
    "PID": lambda: _stepped(_pid()),
    "Tricopter": _tricopter,
    "VelocityController": lambda: it2fpid.VelocityController({"mass": 1.6}, k_v=[2.0, 2.5, 3.0]),
    "VelocitySteps": lambda: it2fpid.VelocitySteps(
        [0.5, 1.0], [[1.0, 0.0, 0.3], [0.0, -0.5, 0.0]], [0.0, 0.2]
    ),
    "Waypoint": lambda: it2fpid.Waypoint([1.0, -2.0, 0.5], gain=1.5, max_speed=1.2, yaw=0.3),
}


def _leaves(value, path="data"):
    """(path, leaf) of every leaf of a nested dict / list."""
    if isinstance(value, dict):
        for k, v in value.items():
            assert isinstance(k, str), (path, k)
            yield from _leaves(v, f"{path}.{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _leaves(v, f"{path}[{i}]")
    else:
        yield path, value


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_to_dict_is_plain_json_and_from_dict_rebuilds_the_same_object(name):
    obj = OBJECTS[name]()
    d = obj.to_dict()
    for path, leaf in _leaves(d):
        assert leaf is None or type(leaf) in (float, int), (path, type(leaf))
    again = type(obj).from_dict(json.loads(json.dumps(d)))
    assert type(again) is type(obj)
    assert again.to_dict() == d
    # the same state as pickling carries (the one description of it)
    assert pickle.dumps(again) == pickle.dumps(obj)


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_from_dict_does_not_modify_its_argument(name):
    d = OBJECTS[name]().to_dict()
    before = copy.deepcopy(d)
    type(OBJECTS[name]()).from_dict(d)
    assert d == before


def test_the_dict_names_the_constructor_arguments_and_the_memory():
    c = _stepped(_fpid())
    d = c.to_dict()
    assert list(d) == [
        "alpha1", "alpha2", "kp", "kd", "ka", "kb", "integral_limit", "derivative_filter",
        "system", "integral", "rate",
    ]  # fmt: skip
    assert d["system"] is None
    # a dict written before controllers took a system (no "system" entry) still reads
    old = {k: v for k, v in d.items() if k != "system"}
    assert type(c).from_dict(old).to_dict() == d
    assert (d["alpha1"], d["alpha2"], d["kp"], d["kb"]) == (0.3, 0.7, 1.1, 1.3)
    assert (d["integral_limit"], d["derivative_filter"]) == (0.75, 0.05)
    assert d["integral"] == c.integral != 0.0
    assert d["rate"] == c.rate is not None
    t = _tricopter()
    d = t.to_dict()
    assert list(d) == ["params", "state", "time"]
    assert d["params"]["mass"] == 1.7 and d["time"] == t.time > 0
    assert d["state"]["rotation"] == t.state["rotation"].tolist()
    assert list(it2fpid.VelocityController().to_dict()) == ["vehicle", "gains", "velocity_integral"]


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_the_field_names_are_the_constructor_parameters(name):
    cls, parameters, _ = io._CLASSES[name]
    try:
        signature = inspect.signature(cls)
    except ValueError:  # an abi3 class has no signature on Python 3.9
        pytest.skip("no signature of a compiled class on this Python")
    listed = list(signature.parameters.values())
    star = {inspect.Parameter.VAR_KEYWORD: "**"}
    gathered = parameters[-1].startswith("**")
    keywords = [p.name for p in listed if gathered and p.kind is p.KEYWORD_ONLY]
    names = tuple(star.get(p.kind, "") + p.name for p in listed if p.name not in keywords)
    if keywords:  # the keywords gathered into the one dict field, each listed by name
        names += (parameters[-1],)
        saved = OBJECTS[name]().to_dict()[parameters[-1][2:]]
        assert set(saved) <= set(keywords), (sorted(saved), keywords)
    assert parameters == names


def test_a_restored_controller_continues_bit_identically():
    c = _stepped(_fpid())
    again = it2fpid.FuzzyPID.from_dict(json.loads(json.dumps(c.to_dict())))
    fresh = _fpid()  # the same constructor arguments, no memory
    outs = [[x.step(*u) for u in INPUTS] for x in (c, again, fresh)]
    assert [v.hex() for v in outs[0]] == [v.hex() for v in outs[1]]
    assert outs[0] != outs[2]  # the memory matters: the comparison above can fail


# the new process loads every file, continues each object with the same inputs and prints
# the bits of what it computes; the test computes the same with the objects it saved
CONTINUE = """
import json, sys
import numpy as np
import it2fpid
INPUTS = json.loads(sys.argv[1])
ROTOR_COMMANDS = json.loads(sys.argv[2])
out = {}
for path in sys.argv[3:]:
    obj = it2fpid.load(path)
    out[path] = continue_(obj)
print(json.dumps(out))
"""

CONTINUE_FN = '''
def continue_(obj):
    """Bits of what the object computes next, as hex strings."""
    import numpy as np
    import it2fpid
    if isinstance(obj, (it2fpid.FuzzyPID, it2fpid.PID)):
        return [obj.step(*u).hex() for u in INPUTS]
    if isinstance(obj, it2fpid.Tricopter):
        bits = []
        for w in ROTOR_COMMANDS:
            obj.step(w, 0.002)
            s = obj.state
            bits += [float(v).hex() for k in sorted(s) for v in np.ravel(s[k])]
        return bits + [obj.time.hex()]
    if isinstance(obj, it2fpid.FuzzySystem):
        s = np.linspace(-1.2, 1.2, 7)
        return [float(v).hex() for v in np.ravel(obj.evaluate(s[:, None], s[None, :]))]
    if isinstance(obj, it2fpid.VelocityController):
        w = obj.command({"velocity": [0.3, -0.2, 0.1]}, [1.0, 0.5, -0.2], 0.4)
        return [float(v).hex() for v in w]
    log = it2fpid.simulate(obj, 1.5, log_dt=0.1)
    return [float(v).hex() for v in np.ravel(log["position"])]
'''


def test_a_saved_object_continues_bit_identically_in_a_new_process(tmp_path):
    objects = {name: make() for name, make in OBJECTS.items()}
    paths = []
    for name, obj in objects.items():
        path = tmp_path / f"{name}.json"
        it2fpid.save(obj, path)
        paths.append(str(path))
    namespace = {"INPUTS": INPUTS, "ROTOR_COMMANDS": ROTOR_COMMANDS}
    exec(CONTINUE_FN, namespace)
    ours = {str(tmp_path / f"{n}.json"): namespace["continue_"](o) for n, o in objects.items()}
    p = subprocess.run(
        [sys.executable, "-c", CONTINUE_FN + CONTINUE, json.dumps(INPUTS)]
        + [json.dumps(ROTOR_COMMANDS)]
        + paths,
        capture_output=True,
        text=True,
        check=True,
        timeout=120,
    )
    theirs = json.loads(p.stdout)
    assert set(theirs) == set(ours)
    for path in ours:
        assert theirs[path] == ours[path], path
        assert len(ours[path]) > 0
    # the controllers' memory is in the file: without it the outputs differ
    fresh = namespace["continue_"](_fpid())
    assert fresh != theirs[str(tmp_path / "FuzzyPID.json")]


def test_the_file_is_versioned_json(tmp_path):
    path = tmp_path / "c.json"
    c = _stepped(_pid())
    assert it2fpid.save(c, path) is None
    doc = json.loads(path.read_text())
    assert doc == {"schema": "it2fpid", "version": 1, "type": "PID", "data": c.to_dict()}
    assert (io.SCHEMA, io.VERSION) == ("it2fpid", 1)
    assert isinstance(it2fpid.load(str(path)), it2fpid.PID)
    assert not [p for p in os.listdir(tmp_path) if p != "c.json"]  # no temporary file left


def _write(tmp_path, doc, name="f.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc) if not isinstance(doc, str) else doc)
    return path


def _doc(**changes):
    doc = {"schema": "it2fpid", "version": 1, "type": "FuzzyPID", "data": _fpid().to_dict()}
    doc.update(changes)
    return doc


def _data(name="FuzzyPID", **changes):
    d = OBJECTS[name]().to_dict()
    d.update(changes)
    return d


BAD_FILES = {
    "newer version": (_doc(version=2), r"invalid version = 2: .*reads version 1 or older"),
    "version 0": (_doc(version=0), r"invalid version = 0"),
    "version not an int": (_doc(version="1"), r"invalid version = '1'"),
    "version a bool": (_doc(version=True), r"invalid version = True"),
    "other schema": (_doc(schema="other"), r"invalid schema = 'other'"),
    "unknown type": (_doc(type="Quadrotor"), r"invalid type = 'Quadrotor'"),
    "data not an object": (_doc(data=[1, 2]), r"invalid data = \[1, 2\]"),
    "extra entry": ({**_doc(), "comment": "x"}, r"invalid file entry 'comment'"),
    "missing entry": ({k: v for k, v in _doc().items() if k != "data"}, r"missing entry 'data'"),
    "not an object": ([1, 2], r"expected a JSON object, got list"),
    "missing field": (
        _doc(data={k: v for k, v in _data().items() if k != "kd"}),
        r"invalid FuzzyPID data: missing field 'kd'",
    ),
    "unknown field": (_doc(data=_data(gain=1.0)), r"invalid FuzzyPID data: unknown field 'gain'"),
    "str for a number": (_doc(data=_data(kp="1")), r"invalid FuzzyPID\.kp = '1'"),
    "bool for a number": (_doc(data=_data(ka=False)), r"invalid FuzzyPID\.ka = False"),
    "list for a number": (_doc(data=_data(integral=[0.5])), r"integral must be a real number"),
    "negative gain": (_doc(data=_data(kb=-1.0)), r"invalid kb = -1\.0"),
    "alpha out of range": (_doc(data=_data(alpha1=1.5)), r"alpha1 = 1\.5"),
    "null for a number": (_doc(data=_data(kd=None)), r"kd must be a real number, got None"),
    "non-finite memory": (_doc(data=_data(integral=math.inf)), r"invalid integral = inf"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_a_bad_file_is_a_value_error_naming_the_entry(tmp_path, case):
    doc, message = BAD_FILES[case]
    path = _write(tmp_path, doc)
    with pytest.raises(ValueError, match=message) as e:
        it2fpid.load(path)
    assert str(e.value).startswith(f"{path}: "), e.value


def _tricopter_data(**params_changes):
    d = _tricopter().to_dict()
    d["params"] = {**d["params"], **params_changes}
    return d


BAD_DICTS = {
    "missing nested field": (
        "Tricopter",
        {
            **_tricopter_data(),
            "params": {k: v for k, v in _tricopter_data()["params"].items() if k != "mass"},
        },
        r"invalid Tricopter\.params: missing field 'mass'",
    ),
    "a constructor keyword that is not a field": (
        "Tricopter",
        _tricopter_data(motor_time_constant=0.02),
        r"invalid Tricopter\.params: unknown field 'motor_time_constant'",
    ),
    "unknown nested field": (
        "Tricopter",
        _tricopter_data(colour=1.0),
        r"invalid Tricopter\.params: unknown field 'colour'",
    ),
    "unknown gain": (
        "VelocityController",
        {**_data("VelocityController"), "gains": {**_data("VelocityController")["gains"], "k": 1}},
        r"invalid VelocityController\.gains: unknown field 'k'",
    ),
    "missing state entry": (
        "Tricopter",
        {**_tricopter_data(), "state": {"position": [0.0, 0.0, 0.0]}},
        r"invalid Tricopter\.state: missing field 'velocity'",
    ),
    "wrong shape": (
        "Tricopter",
        _tricopter_data(inertia=[1.0, 2.0, 3.0]),
        r"invalid inertia = .*shape \[3, 3\]",
    ),
    "bool in a list": (
        "Waypoint",
        _data("Waypoint", position=[1.0, True, 0.0]),
        r"invalid Waypoint\.position\[1\] = True",
    ),
    "params not an object": (
        "Tricopter",
        {**_tricopter_data(), "params": [1.0]},
        r"invalid Tricopter\.params = \[1\.0\]: expected an object",
    ),
    "negative time": ("Tricopter", {**_tricopter_data(), "time": -1.0}, r"invalid time = -1\.0"),
    "rules not a grid": ("FuzzySystem", _data("FuzzySystem", rules=[1.0, 2.0]), r"rules must be"),
}


@pytest.mark.parametrize("case", sorted(BAD_DICTS))
def test_a_bad_dict_is_a_value_error_naming_the_field(case):
    name, data, message = BAD_DICTS[case]
    with pytest.raises(ValueError, match=message):
        getattr(it2fpid, name).from_dict(data)


def test_wrong_python_types_are_type_errors(tmp_path):
    with pytest.raises(TypeError, match="data must be a dict"):
        it2fpid.FuzzyPID.from_dict([1.0])
    with pytest.raises(TypeError, match="obj must be one of FuzzySystem, FuzzyPID"):
        it2fpid.save({"kp": 1.0}, tmp_path / "x.json")
    assert not list(tmp_path.iterdir())


def test_load_of_a_missing_file_raises_its_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        it2fpid.load(tmp_path / "missing.json")
    with pytest.raises(IsADirectoryError):
        it2fpid.load(tmp_path)


def test_load_of_a_file_that_is_not_json_is_a_value_error(tmp_path):
    path = _write(tmp_path, '{"schema": "it2fpid", ')
    with pytest.raises(ValueError, match=r"not an it2fpid file: invalid JSON"):
        it2fpid.load(path)


def test_load_of_a_file_that_is_not_utf8_is_a_value_error(tmp_path):
    path = tmp_path / "f.json"
    path.write_bytes(b'{"schema": "\xff"}')
    with pytest.raises(ValueError, match=r"not an it2fpid file: not UTF-8 text"):
        it2fpid.load(path)


def test_save_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "c.json"
    it2fpid.save(_pid(), path)
    before = path.read_bytes()

    def fail(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(io.os, "replace", fail)
    with pytest.raises(OSError, match="No space left"):
        it2fpid.save(_stepped(_fpid()), path)
    assert path.read_bytes() == before  # the old file, whole
    assert sorted(os.listdir(tmp_path)) == ["c.json"]  # no temporary file left
    monkeypatch.undo()
    with pytest.raises(FileNotFoundError):
        it2fpid.save(_pid(), tmp_path / "no" / "such" / "folder.json")
    assert sorted(os.listdir(tmp_path)) == ["c.json"]


def test_atomic_write_leaves_nothing_when_the_writer_fails(tmp_path):
    def half(tmp):
        with open(tmp, "w") as f:
            f.write("partial")
        raise RuntimeError("writer failed")

    with pytest.raises(RuntimeError, match="writer failed"):
        io.atomic_write(tmp_path / "t.csv", half)
    assert not list(tmp_path.iterdir())

    def whole(tmp):
        with open(tmp, "w") as f:
            f.write("whole")

    io.atomic_write(tmp_path / "t.csv", whole)
    assert (tmp_path / "t.csv").read_text() == "whole"
    mode = (tmp_path / "t.csv").stat().st_mode & 0o777
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask


def test_atomic_write_keeps_a_link_and_writes_a_fifo_in_place(tmp_path):
    import threading

    target = tmp_path / "real.csv"
    target.write_text("old")
    (tmp_path / "link.csv").symlink_to(target)
    it2fpid.save(_pid(), tmp_path / "link.csv")
    assert (tmp_path / "link.csv").is_symlink()
    assert json.loads(target.read_text())["type"] == "PID"
    # a FIFO (like /dev/stdout or /dev/full) is not replaced by a regular file
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()), daemon=True)
    reader.start()
    it2fpid.save(_pid(), fifo)
    reader.join(10)
    assert json.loads(got[0])["type"] == "PID"
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fifo", "link.csv", "real.csv"]


def test_a_file_written_by_hand_loads(tmp_path):
    w = OBJECTS["Waypoint"]()
    doc = {"version": 1, "data": w.to_dict(), "type": "Waypoint", "schema": "it2fpid"}
    path = _write(tmp_path, doc)
    again = it2fpid.load(path)
    assert again.to_dict() == w.to_dict()
    np.testing.assert_array_equal(again.__getnewargs__()[0], [1.0, -2.0, 0.5])


def test_save_and_load_are_exported():
    assert it2fpid.save is io.save and it2fpid.load is io.load
    assert {"save", "load"} <= set(it2fpid.__all__)
    for name in OBJECTS:
        cls = getattr(it2fpid, name)
        assert callable(cls.to_dict) and callable(cls.from_dict)
