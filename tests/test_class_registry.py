"""A ship class is one TOML file: a new one on OODSIM_CLASS_PATH sails the lake, goes out on DIS and
shows in the viewer with nothing else changed; a bad one is a clear error naming the file and field."""

import ast
import csv
import json
import os
import re
import socket
import subprocess
import sys
import time
from importlib import resources
from pathlib import Path

import pytest

from oodsim import geo, shipclass
from oodsim.dis import enums
from oodsim.dis.publisher import Publisher
from oodsim.dis.receiver import Receiver
from oodsim.errors import UserError
from oodsim.ood.colav import Planner
from oodsim.ood.params import DEFAULT_PARAMS
from oodsim.shipclass import SHIP_CLASSES, load_class
from oodsim.sim.simulation import REMOTE_DIMENSIONS, Simulation
from oodsim.viewer import frames
from oodsim.world.scenario import load_scenario

SRC = Path(shipclass.__file__).resolve().parents[1]
FFG_TYPE = [1, 3, 225, 6, 3, 1, 0]


def ffg_toml() -> str:
    """A frigate class written from the CG file: other name, hull, DIS type and head reach; no 3-D hints."""
    text = resources.files("oodsim.classes").joinpath("CG.toml").read_text(encoding="utf-8")
    keep = [line for line in text.splitlines()
            if not line.startswith(("rank", "hull_3d_yd", "silhouette", "stands_in_for", "vls_", "default_for"))]
    text = "\n".join(keep) + "\n"
    for old, new in [('name = "CG"', 'name = "FFG"'),
                     ('"Ticonderoga-class guided-missile cruiser"', '"Oliver Hazard Perry-class frigate"'),
                     ("value = 172.8,", "value = 135.6,"), ("value = 16.8,", "value = 13.7,"),
                     ("value = [1, 3, 225, 3, 1, 1, 0]", f"value = {FFG_TYPE}"),
                     ("head_reach_time_s = { value = 31.0", "head_reach_time_s = { value = 40.0"),
                     ('viewer_colour = "#4aa3ff"', 'viewer_colour = "#e0e060"')]:
        assert old in text, old
        text = text.replace(old, new)
    return text


@pytest.fixture
def ffg(tmp_path, monkeypatch):
    """The FFG class in a temporary directory on OODSIM_CLASS_PATH."""
    d = tmp_path / "classes"
    d.mkdir()
    (d / "FFG.toml").write_text(ffg_toml(), encoding="utf-8")
    monkeypatch.setenv(shipclass.CLASS_PATH_ENV, str(d))
    return d


def lake_with_ffg(tmp_path) -> Path:
    text = resources.files("oodsim.world").joinpath("scenarios/lake.toml").read_text(encoding="utf-8")
    assert 'id = "AOR-1"\nclass = "AOR"' in text
    path = tmp_path / "lake_ffg.toml"
    path.write_text(text.replace('id = "AOR-1"\nclass = "AOR"', 'id = "FFG-7"\nclass = "FFG"'), encoding="utf-8")
    return path


def oodsim(*args, env_dir=None):
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    env.pop(shipclass.CLASS_PATH_ENV, None)
    if env_dir is not None:
        env[shipclass.CLASS_PATH_ENV] = str(env_dir)
    return subprocess.run([sys.executable, "-m", "oodsim.cli", *args], capture_output=True, text=True, env=env,
                          timeout=600)


def test_built_in_classes_are_listed_from_their_files():
    assert tuple(SHIP_CLASSES) == ("CG", "CV", "AOR")
    assert list(shipclass.registry()) == ["CG", "CV", "AOR", "HELO", "SAM", "AIR"]
    assert "FFG" not in SHIP_CLASSES


def test_every_number_in_every_class_file_has_a_source():
    """Numbers stand only as { value, source } (lists too); [class] holds names and the listing rank."""
    for name, c in shipclass.registry().items():
        for section, table in c.data.items():
            for key, entry in table.items():
                if section == "class":
                    assert key == "rank" or isinstance(entry, str), (name, key)
                elif isinstance(entry, dict):
                    assert len(entry["source"]) > 8, (name, section, key)
                else:
                    assert isinstance(entry, (str, list)) and not (isinstance(entry, list) and
                                                                   any(isinstance(v, (int, float)) for v in entry)), \
                        (name, section, key)


def test_new_class_is_registered_everywhere(ffg):
    assert tuple(SHIP_CLASSES) == ("CG", "CV", "AOR", "FFG")
    c = load_class("FFG")
    assert c.length_m == 135.6 and c.head_reach_time_s == 40.0 and c.deck == load_class("CG").deck
    assert c.vls is None and c.sources["length_m"].startswith("US Navy")
    assert enums.class_info("FFG").entity_type == tuple(FFG_TYPE)
    assert enums.guess_class(tuple(FFG_TYPE)) == "FFG"
    assert enums.guess_class((1, 3, 222, 4, 2, 0, 0)) == "CG"  # a foreign destroyer still looks like a CG
    assert REMOTE_DIMENSIONS["FFG"] == (c.length_yd, c.beam_yd)


def test_head_reach_comes_from_the_class_file(ffg):
    """colav-plan's speed lag: the numbers the OOD parameters held, and the new file's own value."""
    p = Planner(dict(DEFAULT_PARAMS))
    assert [p._speed_time(c) for c in ("CV", "AOR", "CG", "FFG")] == [169.0, 234.0, 31.0, 40.0]
    assert p._speed_time("UNKNOWN") == DEFAULT_PARAMS["tcpa_danger"] / 4
    assert not any(k.startswith("head_reach") for k in DEFAULT_PARAMS)


@pytest.mark.slow
def test_new_class_sails_the_lake(tmp_path, ffg):
    """A lake run with the FFG: she moves, the OOD gives her orders, tracks.csv and tracks.png have her."""
    out = tmp_path / "run"
    r = oodsim("run", str(lake_with_ffg(tmp_path)), "--seed", "3", "--duration", "1500", "--quiet", "--out",
               str(out), env_dir=ffg)
    assert r.returncode == 0, r.stderr
    rows = [row for row in csv.DictReader(open(out / "tracks.csv", encoding="utf-8")) if row["id"] == "FFG-7"]
    assert rows and {row["class"] for row in rows} == {"FFG"}
    xy = [(float(row["x"]), float(row["y"])) for row in rows]
    run = sum(((x1 - x0) ** 2 + (y1 - y0) ** 2) ** 0.5 for (x0, y0), (x1, y1) in zip(xy, xy[1:]))
    assert run > 7000.0  # 1,500 s at 12 kt is ~10,000 yd along her track
    events = [json.loads(line) for line in open(out / "events.jsonl", encoding="utf-8")]
    orders = [e for e in events if e["kind"] == "order" and e["entity"] == "FFG-7"]
    assert orders and all(e["rules"] for e in orders)
    assert (out / "tracks.png").stat().st_size > 0


def test_new_class_goes_out_on_dis(ffg):
    """Her Entity State PDUs carry the entity type of her file; a receiver names her class from it."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    frame = geo.Frame(36.6, -121.9)
    rx = Receiver(frame, port=port, site=1, application=10)
    pub = Publisher(frame, port=port, site=1, application=20)
    try:
        pub.step(0.0, ["FFG-7"], ["FFG"], 100.0, 200.0, 0.0, 45.0, 15.0)
        deadline = time.monotonic() + 2.0
        while not rx.tracks and time.monotonic() < deadline:
            rx.poll(0.0)
        (track,) = rx.tracks.values()
        assert tuple(track.entity_type) == tuple(FFG_TYPE)
        assert track.cls == "FFG" and rx.snapshot(0.0).classes == ["FFG"]
    finally:
        pub.close()
        rx.close()


def test_new_class_in_the_viewer_frames(tmp_path, ffg):
    """The world message carries her class's drawing and hull size; the frame rows carry her class."""
    sim = Simulation(load_scenario(str(lake_with_ffg(tmp_path)), seed=3))
    rows = frames.sim_entities(sim, frames.EventStatus())
    me = next(r for r in rows if r["id"] == "FFG-7")
    assert me["cls"] == "FFG" and me["status"] == "underway"
    info = frames.world_message("live", "lake", chart=sim.scenario.chart)["classes"]["FFG"]
    c = load_class("FFG")
    assert info["kind"] == "surface" and info["colour"] == "#e0e060" and info["hull_3d"] is None
    assert info["length"] == round(c.length_yd, 1) and info["beam"] == round(c.beam_yd, 1)
    assert info["silhouette"] == "hull"  # not one the page knows: it draws a hull from length and beam


def test_viewer_falls_back_to_a_hull_from_length_and_beam():
    """The page's drawing code reads silhouettes and sizes from the world message, not class names."""
    static = resources.files("oodsim.viewer").joinpath("static")
    for name in ("app.js", "view3d.js"):
        js = static.joinpath(name).read_text(encoding="utf-8")
        for cls in ("CG", "CV", "AOR"):
            assert f'"{cls}"' not in js and f"{cls}:" not in js, (name, cls)
    assert "info.beam / info.length" in static.joinpath("app.js").read_text(encoding="utf-8")
    assert "c.length, c.beam" in static.joinpath("view3d.js").read_text(encoding="utf-8")


BAD_EDITS = [
    (("value = 135.6,", 'value = "long",'), r"\[particulars\] length_m: value must be a number"),
    (("entity_type = { value = [1, 3, 225, 6, 3, 1, 0]", "entity_type = { value = [1, 3, 225]"),
     r"\[dis\] entity_type: value must be a list of 7 numbers"),
    (('force = "friendly"', 'force = "blue"'), r"\[dis\] force: expected one of other, friendly"),
    (("deck_height_yd = { value = 5.0", "deck_top = { value = 5.0"), r"\[air_ops\] unknown entries deck_top"),
    (("head_reach_time_s = { value = 40.0", "head_reach = { value = 40.0"), r"missing entries head_reach_time_s"),
    (('plot_colour = "tab:blue"', 'plot_color = "tab:blue"'), r"\[display\] unknown entries plot_color"),
    (('viewer_colour = "#e0e060"', 'viewer_colour = "yellow; x: y"'), r"\[display\] viewer_colour: expected #rrggbb"),
]


def bad_class_dir(tmp_path, edit) -> Path:
    d = tmp_path / "bad"
    d.mkdir()
    text = ffg_toml()
    assert edit[0] in text
    (d / "FFG.toml").write_text(text.replace(*edit), encoding="utf-8")
    return d


@pytest.mark.parametrize("edit, field", BAD_EDITS)
def test_bad_class_file_names_file_and_field(tmp_path, monkeypatch, edit, field):
    d = bad_class_dir(tmp_path, edit)
    monkeypatch.setenv(shipclass.CLASS_PATH_ENV, str(d))
    with pytest.raises(UserError, match=re.escape(str(d / "FFG.toml")) + ": .*" + field):
        shipclass.registry()


@pytest.mark.slow
def test_bad_class_file_exits_2_without_traceback(tmp_path):
    """Every command reads the class path: `oodsim run` stops with one line and exit code 2."""
    d = bad_class_dir(tmp_path, BAD_EDITS[0][0])
    r = oodsim("run", "lake", "--duration", "10", "--quiet", "--out", str(tmp_path / "run"), env_dir=d)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert re.search(re.escape(str(d / "FFG.toml")) + ": " + BAD_EDITS[0][1], r.stderr), r.stderr


def test_duplicate_class_and_missing_directory_are_errors(tmp_path, monkeypatch):
    d = tmp_path / "dup"
    d.mkdir()
    (d / "CG2.toml").write_text(ffg_toml().replace('name = "FFG"', 'name = "CG"'), encoding="utf-8")
    monkeypatch.setenv(shipclass.CLASS_PATH_ENV, str(d))
    with pytest.raises(UserError, match="class 'CG' is already defined by classes/CG.toml"):
        shipclass.registry()
    monkeypatch.setenv(shipclass.CLASS_PATH_ENV, str(tmp_path / "nowhere"))
    with pytest.raises(UserError, match="is not a directory"):
        shipclass.registry()


def test_no_import_cycle_between_shipclass_and_dynamics():
    """dynamics/ship.py takes classes by their attributes and imports nothing from shipclass."""
    tree = ast.parse((SRC / "oodsim" / "dynamics" / "ship.py").read_text(encoding="utf-8"))
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not any(m and m.endswith("shipclass") for m in imported)
