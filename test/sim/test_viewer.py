"""The rigs' windows under a virtual display: framed, followed, no debug panels, as a user sees."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

pytestmark = pytest.mark.process

#: Each run, in a process of its own (one PyBullet window per process), saves the X screen after
#: each whole gait cycle; the walking run is the damper scheme's, the hanging one the default.
SCRIPT = """
import os, sys
from PIL import ImageGrab
out, rig = sys.argv[1], sys.argv[2]
def grab(k, trace):
    ImageGrab.grab(xdisplay=os.environ["DISPLAY"]).save(f"{out}/{rig}_{k}.png")
if rig == "biped":
    from brhl_ros.loop.biped_replica import run_biped_loop
    run_biped_loop({"plant": {"gui": True}}, 2.0, "damper", on_stride=grab)
else:
    from brhl_ros.config import load_layers
    from brhl_ros.loop.replica import run_loop
    from brhl_ros.resources import share_file
    config = load_layers(share_file("config", "brhl.yaml"))
    config["plant"]["gui"] = True
    run_loop(config, 1.0, on_stride=grab)
"""
#: The window (brhl_ros.sim.viewer.WINDOW_SIZE) on a screen of the same size.
W, H = 1280, 800


@pytest.fixture(scope="module")
def display():
    """Start Xvfb on a free display for the module; give its name."""
    exe = shutil.which("Xvfb")
    if exe is None:
        pytest.skip("Xvfb (Debian xvfb) is not installed")
    n = next(n for n in range(90, 400) if not Path(f"/tmp/.X11-unix/X{n}").exists()
             and not Path(f"/tmp/.X{n}-lock").exists())
    proc = subprocess.Popen([exe, f":{n}", "-screen", "0", f"{W}x{H}x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 20.0
    while not Path(f"/tmp/.X11-unix/X{n}").exists():
        assert proc.poll() is None and time.monotonic() < deadline, "Xvfb did not start"
        time.sleep(0.05)
    yield f":{n}"
    proc.terminate()
    proc.wait(timeout=10)


def _shots(display, tmp_path, rig):
    env = {**os.environ, "DISPLAY": display}
    r = subprocess.run([sys.executable, "-c", SCRIPT, str(tmp_path), rig], env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    shots = sorted(tmp_path.glob(f"{rig}_*.png"))
    assert shots
    return [np.asarray(Image.open(s).convert("RGB")).astype(int) for s in shots]


def _no_panels(img):
    """Return whether the debug panels are off: theirs and the previews are white (min >= 235)."""
    return (img.min(axis=2) >= 235).mean() < 0.005


def _box(mask):
    ys, xs = np.nonzero(mask)
    return xs.min(), xs.max(), ys.min(), ys.max()


def test_the_walking_rigs_window_frames_and_follows_its_pelvis(display, tmp_path):
    """The walking rig's window: no panels, the trunk large and centred after each cycle."""
    # The trunk is the dark grey box (rendered (54, 54, 58) under the default light): after one
    # and after two cycles (the pelvis 0.97 m further on) its centre stays within 5 % of the
    # window's width of the middle (the camera follows), its height is at least 10 % of the
    # window's (at PyBullet's default 5 m it is 4 %), the belt's marks (dark lines) cross the floor
    # on both sides of the rig, and the reference's text is there (dark blue).
    shots = _shots(display, tmp_path, "biped")
    assert len(shots) == 2
    for img in shots:
        assert img.shape == (H, W, 3) and _no_panels(img)
        trunk = (np.abs(img - np.array([54, 54, 58])) <= 12).all(axis=2)
        x0, x1, y0, y1 = _box(trunk)
        assert abs(0.5 * (x0 + x1) - W / 2) < 0.05 * W
        assert y1 - y0 >= 0.10 * H
        floor_marks = (img[y1:, :, :].max(axis=2) < 70)
        cols = np.nonzero(floor_marks.any(axis=0))[0]
        assert cols.min() < 0.25 * W and cols.max() > 0.75 * W
        text = (img[..., 2] - img[..., 0] > 40) & (img[..., 0] < 60)
        assert text[:y0 + 20].sum() > 200


def test_the_hanging_legs_window_frames_the_leg(display, tmp_path):
    """The hanging leg's window: no panels, the leg filling a third of the height or more."""
    # The leg's links are the package's colours, none of them the sky's (178, 178, 204): what is
    # not sky spans at least a third of the window's height (5 m away it was a few per cent).
    (img,) = _shots(display, tmp_path, "hanging")
    assert img.shape == (H, W, 3) and _no_panels(img)
    leg = (np.abs(img - np.array([178, 178, 204])) > 20).any(axis=2)
    x0, x1, y0, y1 = _box(leg)
    assert y1 - y0 >= H / 3 and abs(0.5 * (x0 + x1) - W / 2) < 0.15 * W
