"""Walking references kept on disk: the one built read back, a new name for any change."""

from __future__ import annotations

import numpy as np

from brhl_ros.sim import reference_cache as C
from brhl_ros.sim import walking_reference as W


def test_a_reference_read_back_from_disk_is_the_one_built(tmp_path, monkeypatch):
    """Built once and kept; a new process's read gives the same samples to the last bit."""
    monkeypatch.setenv(C.CACHE_DIR_ENV, str(tmp_path))
    W._BUILT.clear()
    built = W.load_walking_reference(105.0, design=W.design_for({}))
    assert len(list((tmp_path / "walking_reference").glob("*.pkl"))) == 1
    W._BUILT.clear()  # as another process would start
    read = W.load_walking_reference(105.0, design=W.design_for({}))
    assert read is not built
    ts = np.linspace(0.0, 2.0 * built.cycle_s, 401)
    assert all(built.sample(t) == read.sample(t) for t in ts)
    assert all(built.planned_foot_forces(t) == read.planned_foot_forces(t) for t in ts)


def test_every_input_and_the_code_name_another_reference(tmp_path):
    """Another value, file or code fingerprint gives another name; the same ones the same."""
    a, b = tmp_path / "a.urdf", tmp_path / "b.urdf"
    a.write_text("<robot/>")
    b.write_text("<robot name='x'/>")
    design = W.design_for({})
    key = C.reference_key((105.0, design), [a])
    assert key == C.reference_key((105.0, design), [a])
    assert key != C.reference_key((106.0, design), [a])
    assert key != C.reference_key((105.0, W.design_for({"plan.weight_n": 700.0})), [a])
    assert key != C.reference_key((105.0, design), [b])
    assert len(C.code_fingerprint()) == 64


def test_a_damaged_or_unwritable_cache_only_costs_a_build(tmp_path, monkeypatch):
    """A truncated file reads as none; a directory that cannot be made is not kept, no error."""
    monkeypatch.setenv(C.CACHE_DIR_ENV, str(tmp_path))
    (tmp_path / "walking_reference").mkdir()
    (tmp_path / "walking_reference" / "k.pkl").write_bytes(b"\x80\x05trunc")
    assert C.load("k") is None
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv(C.CACHE_DIR_ENV, str(blocker))  # a file where the directory should be
    C.store("k", {"x": 1})
    assert C.load("k") is None
    monkeypatch.setenv(C.CACHE_DIR_ENV, "")
    assert C.cache_dir() is None and C.load("k") is None
