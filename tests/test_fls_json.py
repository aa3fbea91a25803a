"""``it2fpid.save`` / ``it2fpid.load`` of the general systems (``fls.TSK``, ``fls.Mamdani``):
every set constructor, sets read from files, both kinds of system; the same outputs bit for
bit after a JSON round trip; a broken document named by its field."""

from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

import it2fpid
from it2fpid import fls

INF = float("inf")
DATA = pathlib.Path(__file__).parent / "data"


def every_set() -> dict[str, fls.IT2Set]:
    return {
        "tri": fls.tri(-INF, -1, 0, alpha=0.6),
        "tri_lower": fls.tri(-1, 0, 1, lower=(-0.5, 0, 0.5, 0.8)),
        "trap": fls.trap(0, 1, INF, INF, lower_scale=0.9, lower_lag=(0.1, 0.3)),
        "gauss_mean": fls.gauss((-0.2, 0.2), 0.5),
        "gauss_sigma": fls.gauss(0.5, (0.2, 0.4)),
        "gauss": fls.gauss(-0.5, 0.3, lower_scale=0.7),
        "gbell": fls.gbell(0.5, 2, 0.2, alpha=0.5),
        "sigmoid": fls.sigmoid(4, 0.5, lower_lag=0.1),
        "pair": fls.pair(fls.tri(-2, 0, 2), fls.tri(-1, 0, 1)),
    }


def tsk() -> fls.TSK:
    sets = every_set()
    rules = [f"if e is {s} and de is not {s} then u = [-0.5, {i / 10}]" for i, s in enumerate(sets)]
    rules.append("if e is tri or de is gauss then u = 0.5 + 2 e - de with 0.7")
    return fls.TSK({"e": sets, "de": sets}, rules, reducer="ekm", t_norm="min")


def mamdani() -> fls.Mamdani:
    e = {"N": fls.tri(-INF, -1, 0, alpha=0.6), "P": fls.tri(0, 1, INF, alpha=0.6)}
    u = {"neg": fls.gauss(-0.6, (0.15, 0.3)), "pos": fls.trap(0, 0.5, 0.7, 1, alpha=0.4)}
    return fls.Mamdani(
        {"e": e},
        {"u": u},
        ["if e is N then u is neg", "if e is P then u is pos with 0.5"],
        domains={"u": (-1, 1)},
        method="cos",
        points=501,
        reducer="bmm",
        bmm=(0.3, 0.6),
    )


X = np.random.default_rng(7).uniform(-2, 2, (200, 2))


@pytest.mark.parametrize("make", [tsk, mamdani])
def test_a_system_saved_and_loaded_gives_the_same_outputs_bit_for_bit(make, tmp_path):
    system = make()
    x = X if len(system.inputs) == 2 else X[:, :1]
    path = tmp_path / "system.json"
    it2fpid.save(system, path)
    doc = json.loads(path.read_text())
    assert doc["type"] == f"fls.{type(system).__name__}" and doc["version"] == it2fpid.io.VERSION
    again = it2fpid.load(path)
    assert type(again) is type(system) and again == system
    assert np.array_equal(again.evaluate(x), system.evaluate(x))
    assert np.array_equal(np.array(again.interval(x)), np.array(system.interval(x)))


def test_sets_read_from_a_file_save_and_load(tmp_path):
    system = fls.read(DATA / "it2_pd.t2fis")
    path = tmp_path / "read.json"
    it2fpid.save(system, path)
    again = it2fpid.load(path)
    x = np.random.default_rng(3).uniform(-1, 1, (100, len(system.inputs)))
    assert again == system and np.array_equal(again.evaluate(x), system.evaluate(x))


def test_a_broken_document_is_named_by_its_field(tmp_path):
    good = {"schema": "it2fpid", "version": 1, "type": "fls.TSK", "data": fls.to_plain(tsk())}

    def load(doc):
        path = tmp_path / "bad.json"
        path.write_text(json.dumps(doc))
        return it2fpid.load(path)

    def broken(edit):
        doc = json.loads(json.dumps(good))
        edit(doc["data"])
        return doc

    with pytest.raises(ValueError, match="missing field 'rules'"):
        load(broken(lambda d: d.pop("rules")))
    with pytest.raises(ValueError, match="unknown field 'extra'"):
        load(broken(lambda d: d.update(extra=1)))
    with pytest.raises(ValueError, match=r"inputs\.e\.tri.*a set must be"):
        load(broken(lambda d: d["inputs"]["e"]["tri"].update(set="spline")))
    with pytest.raises(ValueError, match=r"inputs\.e\.tri"):
        load(broken(lambda d: d["inputs"]["e"]["tri"]["args"].pop()))
    with pytest.raises(ValueError, match=r"rules\[0\]"):
        load(broken(lambda d: d["rules"].__setitem__(0, "if e is nothing then u = 1")))
    with pytest.raises(ValueError, match="type = 'fls.Spline'"):
        load({**good, "type": "fls.Spline"})
    with pytest.raises(TypeError, match="fls.TSK or fls.Mamdani"):
        it2fpid.save(object(), tmp_path / "x.json")
