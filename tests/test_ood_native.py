"""The compiled fact writer's start-up check (ood/native.py): it passes with this clipspy, and when it
fails the engine writes through clipspy instead, warns once, and decides the same."""

import json
import warnings

import pytest

from oodsim.cli import main
from oodsim.ood import OODEngine, native
from test_ood_engine import meeting
from test_ood_support import contacts


def fail_check(monkeypatch):
    """Make the version check fail and forget this process's earlier answer."""
    monkeypatch.setattr(native, "CLIPSPY_VERSIONS", ("0.9.",))
    monkeypatch.setattr(native, "_PROBLEM", native._UNCHECKED)


def test_the_check_passes_with_this_clipspy_and_the_engine_writes_through_compiled_code():
    assert native.check() is None  # version, symbols, declarations and the probe fact's round trip
    eng = OODEngine("open")
    assert eng.native and all(t.writer is not None for t in eng.sync.tables)
    assert eng.quiet_reason is None


@pytest.mark.parametrize("change, words", [
    (lambda m: m.setattr(native, "CLIPSPY_VERSIONS", ("0.9.",)), "knows 0.9.x"),
    (lambda m: m.setitem(native._DECLARED, "FMModify", "int(*)(void)"), "declares FMModify as struct fact"),
    (lambda m: m.setattr(native, "_C_FUNCTIONS", native._C_FUNCTIONS + ("FMPutSlotQuaternion",)),
     "no FMPutSlotQuaternion"),
])
def test_the_check_names_what_it_found_wrong(monkeypatch, change, words):
    change(monkeypatch)
    assert words in native.check()


def test_a_failed_check_writes_through_clipspy_with_one_warning_and_the_same_orders(monkeypatch):
    s = meeting()
    reference = OODEngine("open")
    expected = [reference.decide(t, s, contacts(s)) for t in (0.0, 0.1)]
    fail_check(monkeypatch)
    with pytest.warns(native.NativePathWarning, match=r"fact writer is off \(clipspy 1\.0"):
        eng = OODEngine("open")
    assert not eng.native and all(t.writer is None for t in eng.sync.tables)
    assert eng.quiet_reason == "no compiled fact writer"
    got = [eng.decide(t, s, contacts(s)) for t in (0.0, 0.1)]
    assert expected[0], "no orders: nothing was compared"
    assert got == expected
    assert eng.facts("contact") == reference.facts("contact")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        OODEngine("open")  # the check ran once for the process: no second warning


def orders(out):
    return [e for e in map(json.loads, (out / "events.jsonl").read_text().splitlines()) if e["kind"] == "order"]


@pytest.mark.slow
def test_a_lake_run_with_the_check_failed_gives_the_same_tracks_and_orders(tmp_path, capsys, monkeypatch):
    args = ["run", "lake", "--seed", "3", "--duration", "900", "--quiet", "--out"]
    assert main(args + [str(tmp_path / "native")]) == 0
    fail_check(monkeypatch)
    with pytest.warns(native.NativePathWarning):
        assert main(args + [str(tmp_path / "clipspy")]) == 0
    assert len(orders(tmp_path / "native")) >= 5
    assert orders(tmp_path / "clipspy") == orders(tmp_path / "native")
    assert (tmp_path / "clipspy" / "tracks.csv").read_bytes() == (tmp_path / "native" / "tracks.csv").read_bytes()
