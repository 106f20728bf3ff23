"""pytest tests of the sonovox Python package (ctypes over libsonovox.so), run by ctest in a venv."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import sonovox

LIVER = 108


@pytest.fixture(scope="module")
def sim():
    with sonovox.Simulator(body="phantom", validation=True) as s:
        yield s


@pytest.fixture(scope="module")
def default_scan(sim):
    return sim.scan()


def test_installed_package_finds_the_library_beside_it():
    assert Path(sonovox.library_path()).parent == Path(sonovox.__file__).resolve().parent
    assert sonovox.version() == sonovox.__version__


def test_default_view_is_the_liver_with_speckle(sim, default_scan):
    image, labels, envelope = default_scan
    assert image.dtype == np.uint8 and labels.dtype == np.uint8 and envelope.dtype == np.float32
    assert image.shape == (512, 512) and labels.shape == (512, 512)
    assert envelope.shape == (256, 1024)
    liver = labels == LIVER
    assert liver.sum() > 5000, "the default view shows the liver"
    assert (image[labels == 0] == 0).mean() > 0.9, "black outside the fan"
    speckle = image[liver].astype(float)
    assert 20 < speckle.mean() < 235
    assert speckle.std() > 6, "liver parenchyma is speckled, not flat"
    assert np.isfinite(envelope).all() and (envelope >= 0).all() and envelope.max() > 0
    info = sim.frame_info
    assert info["position_mm"][0] < 250, "snapped from x = 250 onto the skin"
    assert info["beam"] == pytest.approx((-1, 0, 0))
    assert info["probe"]["depth_mm"] == 180


def test_same_seed_same_image_other_seed_other_speckle(sim, default_scan):
    image, labels, _ = default_scan
    again, labels2, env = sim.scan(envelope=False)
    assert env is None
    assert np.array_equal(image, again) and np.array_equal(labels, labels2)
    other, labels3, _ = sim.scan(probe={"type": "convex", "depth_mm": 180, "seed": 99}, envelope=False)
    assert np.array_equal(labels, labels3), "the anatomy does not depend on the seed"
    liver = labels == LIVER
    assert (other[liver] != image[liver]).mean() > 0.5


def test_probe_dict_and_placement(sim):
    image, labels, env, mask = sim.scan(
        probe={"type": "linear", "depth_mm": 50, "image_size": (200, 160), "lines": 128, "samples": 400},
        placement={"position_mm": (250, -60, 1150), "beam": (-1, 0, 0), "lateral": (0, 0, 1), "snap_to_skin": True},
        mask=True)
    assert image.shape == (160, 200) and env.shape == (128, 400) and mask.shape == (160, 200)
    assert (mask == 255).mean() > 0.3
    assert sim.frame_info["probe"]["type"] == "linear"
    assert sim.timings["host_scan"] > 0 and "sample" in sim.timings


def test_bad_arguments_raise_with_the_library_message(sim):
    with pytest.raises(sonovox.SonovoxError) as e:
        sim.scan(probe={"type": "convex", "lines": 0})
    assert e.value.status == "SVX_ERROR_INVALID_ARGUMENT" and "lines" in e.value.message
    with pytest.raises(sonovox.SonovoxError) as e:
        sim.scan(placement={"position_mm": (float("nan"), 0, 1000), "beam": (-1, 0, 0), "lateral": (0, 0, 1)})
    assert "NaN" in e.value.message
    with pytest.raises(sonovox.SonovoxError) as e:
        sim.scan(placement={"position_mm": (2000, 0, 1000), "beam": (1, 0, 0), "lateral": (0, 0, 1),
                            "snap_to_skin": True})
    assert e.value.status == "SVX_ERROR_NOT_FOUND"
    with pytest.raises(ValueError):
        sim.scan(probe={"type": "curved"})
    with pytest.raises(ValueError):
        sim.scan(probe={"depth": 10})
    with pytest.raises(sonovox.SonovoxError) as e:
        sim.set_breath(0.25)
    assert "no rig" in e.value.message
    with pytest.raises(sonovox.SonovoxError):
        sonovox.Simulator(body="/no/such/body")


def test_slices(sim):
    axial = sim.slice(origin_mm=(0, 0, 1150), normal=(0, 0, -1), up=(1, 0, 0), size=(300, 200), pixel_mm=2)
    assert axial.shape == (200, 300)
    assert (axial == LIVER).sum() > 500
    lo, hi = sim.body_info["bbox_mm"]
    outside = sim.slice(origin_mm=(0, 0, hi[2] + 50), normal=(0, 0, 1), up=(1, 0, 0), size=(64, 64), pixel_mm=2)
    assert not outside.any(), "above the head is air"
    # The liver lies on the body's right (-y): a sagittal plane at y = -70 shows far more of it than y = +70.
    right = sim.slice(origin_mm=(0, -70, 1150), normal=(0, 1, 0), up=(0, 0, 1), size=(200, 200), pixel_mm=2)
    left = sim.slice(origin_mm=(0, 70, 1150), normal=(0, 1, 0), up=(0, 0, 1), size=(200, 200), pixel_mm=2)
    assert (right == LIVER).sum() > 3 * max(1, (left == LIVER).sum())
    with pytest.raises(sonovox.SonovoxError):
        sim.slice(normal=(0, 0, 0))


def test_mesh_export(sim, tmp_path):
    stats = sim.export_mesh(tmp_path / "skin.glb", method="greedy")
    assert stats["triangles"] > 1000 and (tmp_path / "skin.glb").stat().st_size > 10000
    with pytest.raises(sonovox.SonovoxError):
        sim.export_mesh(tmp_path / "skin.obj")


def test_rig_pose_breath():
    """With a rig: breathing moves the liver, and back at phase 0 the rest labels come back bit for bit."""
    s = sonovox.Simulator(body="phantom", rig="phantom", validation=True)
    with s:
        rest, rest_labels, _ = s.scan(envelope=False)
        s.set_breath(0.5)
        _, inhaled_labels, _ = s.scan(envelope=False)
        assert (inhaled_labels != rest_labels).mean() > 0.005, "full inhalation moves the organs"
        inhaled_slice = s.slice(origin_mm=(0, -70, 1100), normal=(0, 1, 0), up=(0, 0, 1), size=(150, 150), pixel_mm=2)
        s.set_breath(0.0)
        _, back, _ = s.scan(envelope=False)
        assert np.array_equal(back, rest_labels)
        rest_slice = s.slice(origin_mm=(0, -70, 1100), normal=(0, 1, 0), up=(0, 0, 1), size=(150, 150), pixel_mm=2)
        assert ((inhaled_slice == LIVER) != (rest_slice == LIVER)).sum() > 50, "the posed slice follows the breath"
        s.set_pose("arms_raised_90")  # a shipped pose by name; the liver view is on the trunk, still liver
        _, posed_labels, _ = s.scan(envelope=False)
        assert (posed_labels == LIVER).sum() > 2000
        with pytest.raises(sonovox.SonovoxError) as e:
            s.set_pose({"joints": {"no_such_joint": {"euler_deg": [10, 0, 0]}}})
        assert "no_such_joint" in e.value.message


def test_sonovox_library_environment_variable(tmp_path):
    src = os.environ.get("SONOVOX_PYTHON_SOURCE")
    lib = os.environ.get("SONOVOX_TEST_LIBRARY")
    if not src or not lib:
        pytest.skip("run by ctest (SONOVOX_PYTHON_SOURCE, SONOVOX_TEST_LIBRARY)")
    code = "import sonovox; print(sonovox.library_path()); print(sonovox.version())"
    env = dict(os.environ, PYTHONPATH=src, SONOVOX_LIBRARY=lib)
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == [lib, sonovox.__version__]
    env["SONOVOX_LIBRARY"] = str(tmp_path / "missing.so")
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True, text=True)
    assert out.returncode != 0 and "SONOVOX_LIBRARY" in out.stderr


@pytest.mark.parametrize("fault, status", [("alloc-named:us pixels", "SVX_ERROR_OUT_OF_MEMORY"),
                                           ("submit:1", "SVX_ERROR_DEVICE_LOST")])
def test_gpu_faults_raise_sonovox_error_with_the_status(fault, status):
    # The fault plan is read once per process: each case runs in a fresh interpreter.
    code = ("import sonovox\n"
            "try:\n"
            "    with sonovox.Simulator(body='phantom:8', validation=True) as s:\n"
            "        s.scan()\n"
            "    print('no error')\n"
            "except sonovox.SonovoxError as e:\n"
            "    print('status', e.status)\n"
            "    print('message', e)\n")
    env = dict(os.environ, SONOVOX_GPU_FAULT=fault)
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert f"status {status}" in r.stdout, r.stdout + r.stderr
    assert ("VK_ERROR_OUT_OF_DEVICE_MEMORY" if "alloc" in fault else "VK_ERROR_DEVICE_LOST") in r.stdout
