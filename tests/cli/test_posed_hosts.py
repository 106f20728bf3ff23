"""Every posed host path of the CLI, tried as a user would: batch, render, scan and pose with a rig, and a
GPU job that outlasts a deliberately tiny submit timeout. Each checks the exit status (a signal is a crash:
returncode < 0), the message, and that nothing is left half-written (no temporaries, no output on failure).

Run by ctest with Debian's python3 + pytest (standard library only); SONOVOX_CLI names the binary. The real
body (../shared/austinman) is used where present: in CI (CI=true) its absence fails, elsewhere it skips."""
import json
import os
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "capi"))
from test_batch import read_png_gray  # noqa: E402  (the PNG decoder of the batch tests)

SONOVOX = os.environ.get("SONOVOX_CLI", "sonovox")
SMALL = ["--lines", "64", "--samples", "256", "--image", "128,128"]
# phantom:4: the same anatomy as the 2 mm default at an eighth of the voxels (the rig set-up is per voxel).
BODY = "phantom:4"
SHARED = Path(__file__).resolve().parents[3] / "shared" / "austinman"


def sonovox(*args, env=None, check=True, timeout=900):
    e = dict(os.environ)
    e.update(env or {})
    p = subprocess.run([SONOVOX, *map(str, args)], capture_output=True, text=True, env=e, timeout=timeout)
    assert p.returncode >= 0, f"killed by signal {-p.returncode}: {p.stderr[-2000:]}"
    if check:
        assert p.returncode == 0, p.stderr[-4000:]
    return p


def leftovers(folder):
    return [p.name for p in Path(folder).rglob("*") if ".tmp." in p.name]


def austinman(res="2mm"):
    d = SHARED / res
    if not d.is_dir():
        if os.environ.get("CI") == "true":
            pytest.fail(f"{d} is missing: CI must have ../shared beside the checkout")
        pytest.skip(f"{d} not present (the real AustinMan data lives in ../shared)")
    return d


# ---- batch --rig --------------------------------------------------------------------------------------

def records(out, name="index.json"):
    idx = json.loads((Path(out) / name).read_text())
    return idx, [json.loads((Path(out) / f["record"]).read_text()) for f in idx["frames"]]


def test_batch_rig_random_poses_and_breathing_exit_0(tmp_path):
    out = tmp_path / "out"
    sonovox("batch", BODY, "--rig", "phantom", "--random", "4", "--seed", "2", "--out", out, *SMALL)
    idx, recs = records(out)
    assert idx["complete"] and idx["rendered_this_run"] == 4 and idx["rig"] == "phantom"
    assert {r["pose"] for r in recs} - {"rest"}, "random frames draw shipped poses"
    assert all(0.0 <= r["breath_phase"] < 1.0 for r in recs) and len({r["breath_phase"] for r in recs}) == 4
    assert all(r["mapping"] == "inverse" for r in recs if r["pose"] != "rest" or r["breath_phase"] != 0)
    for f in idx["frames"]:
        w, h, img = read_png_gray(out / f["image"])
        assert sum(v != 0 for row in img for v in row) > w * h // 10, f"frame {f['id']} shows a fan"
    assert not leftovers(out)


def test_batch_rig_rest_only_exit_0(tmp_path):
    out = tmp_path / "out"
    sonovox("batch", BODY, "--rig", "phantom", "--poses", "rest", "--breath", "0",
            "--random", "3", "--seed", "4", "--out", out, *SMALL)
    idx, recs = records(out)
    assert idx["complete"] and [r["pose"] for r in recs] == ["rest"] * 3 and {r["breath_phase"] for r in recs} == {0}
    assert all(r["mapping"] == "identity" for r in recs), "identity at rest"


def test_batch_rig_plan_with_poses_and_defaults(tmp_path):
    plan = tmp_path / "plan.jsonl"
    frame = {"probe": {"type": "convex", "lines": 64, "samples": 256, "image_size": [128, 96]},
             "placement": {"position_mm": [250, -70, 1150], "beam": [-1, 0, 0], "lateral": [0, 0, 1]}}
    lines = [dict(frame, pose="arm_forward", breath_phase=0.37), dict(frame), dict(frame, pose="rest", breath_phase=0)]
    plan.write_text("\n".join(json.dumps(x) for x in lines) + "\n")
    out = tmp_path / "out"
    # --pose / --breath are the defaults of a plan line that names none; the phantom's rig is implied.
    sonovox("batch", BODY, "--pose", "torso_twist_30", "--breath", "0.61", "--plan", plan, "--out", out)
    idx, recs = records(out)
    assert idx["rig"] == "phantom"
    assert [(r["pose"], r["breath_phase"]) for r in recs] == [("arm_forward", 0.37), ("torso_twist_30", 0.61),
                                                              ("rest", 0)]
    # A plan that poses a body without a rig is refused before anything is written.
    vdb = tmp_path / "body.vdb"
    sonovox("convert", "phantom:8", vdb)
    refused = sonovox("batch", vdb, "--plan", plan, "--out", tmp_path / "o2", check=False)
    assert refused.returncode == 2 and "--rig" in refused.stderr
    assert not (tmp_path / "o2" / "frames").exists() or not list((tmp_path / "o2" / "frames").iterdir())


def test_batch_rig_shards_equal_one_run(tmp_path):
    whole, split = tmp_path / "whole", tmp_path / "split"
    common = ["--rig", "phantom", "--random", "3", "--seed", "9", *SMALL]
    sonovox("batch", BODY, *common, "--out", whole)
    for i in range(2):
        sonovox("batch", BODY, *common, "--out", split, "--shard", f"{i}/2")
    names = [f["id"] for f in json.loads((whole / "index.json").read_text())["frames"]]
    for n in names:  # frame i depends only on (seed, i), posed or not
        assert (whole / "frames" / f"{n}.png").read_bytes() == (split / "frames" / f"{n}.png").read_bytes(), n
        assert (whole / "frames" / f"{n}_labels.png").read_bytes() == (split / "frames" / f"{n}_labels.png").read_bytes()


def test_batch_rig_resume_after_a_kill(tmp_path):
    out = tmp_path / "out"
    args = ["batch", BODY, "--rig", "phantom", "--random", "5", "--seed", "13", "--out", str(out), *SMALL]
    proc = subprocess.Popen([SONOVOX, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 600
    while time.time() < deadline and proc.poll() is None:
        if len(list((out / "frames").glob("*.json"))) >= 2:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    finished = {p.name: p.stat().st_mtime_ns for p in (out / "frames").glob("*.json")}
    assert finished, "at least one frame was done before the kill"
    sonovox(*args, "--resume")
    idx, recs = records(out)
    assert idx["complete"] and len(idx["frames"]) == 5 and idx["skipped_finished"] == len(finished)
    assert {n: (out / "frames" / n).stat().st_mtime_ns for n in finished} == finished
    assert not leftovers(out)
    # The resumed frames equal a fresh run's.
    fresh = tmp_path / "fresh"
    sonovox("batch", BODY, "--rig", "phantom", "--random", "5", "--seed", "13", "--out", fresh, *SMALL)
    for f in idx["frames"]:
        assert (out / f["image"]).read_bytes() == (fresh / f["image"]).read_bytes(), f["id"]


# ---- scan / render / pose with a rig --------------------------------------------------------------------

LIVER_VIEW = ["--probe", "convex", "--at", "250,-70,1150", "--beam", "-1,0,0", "--lateral", "0,0,1", "--snap-to-skin"]


def test_scan_with_rig_pose_and_breath(tmp_path):
    rest, posed = tmp_path / "rest_labels.png", tmp_path / "posed_labels.png"
    sonovox("scan", BODY, *LIVER_VIEW, *SMALL, "--out", tmp_path / "rest.png", "--labels", rest)
    p = sonovox("scan", BODY, "--rig", "phantom", "--pose", "torso_twist_30", "--breath", "0.5", *LIVER_VIEW,
                *SMALL, "--out", tmp_path / "posed.png", "--labels", posed, "--json")
    assert json.loads(p.stdout)["mapping"] == "inverse"
    _, _, a = read_png_gray(rest)
    _, _, b = read_png_gray(posed)
    changed = sum(x != y for ra, rb in zip(a, b) for x, y in zip(ra, rb))
    assert changed > 128 * 128 // 50, "the twist and the breath move the anatomy under the probe"


def test_render_with_rig(tmp_path):
    out = tmp_path / "view.png"
    sonovox("render", "phantom:4", "--rig", "phantom", "--pose", "arms_raised_90", "--breath", "0.3",
            "--size", "160,120", "--out", out, "--json")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and not leftovers(tmp_path)


def glb_nodes(path):
    data = Path(path).read_bytes()
    magic, version, length = struct.unpack("<4sII", data[:12])
    assert magic == b"glTF" and version == 2 and length == len(data)
    n, kind = struct.unpack("<I4s", data[12:20])
    assert kind == b"JSON"
    doc = json.loads(data[20:20 + n])
    return [node.get("name", "") for node in doc["nodes"]], doc


def test_pose_exports_skin_and_every_tissue_layer(tmp_path):
    out = tmp_path / "posed.glb"
    p = sonovox("pose", "phantom:4", "--rig", "phantom", "--pose", "arms_raised_90", "--breath", "0.4", "--out", out,
                "--json")
    stats = json.loads(p.stdout)
    names = [l["name"] for l in stats["layers"]]
    assert names[0] == "skin" and len(names) >= 6, names
    nodes, _ = glb_nodes(out)
    assert len(nodes) == len(names), (nodes, names)
    # Same layers as `sonovox mesh --all` (one node per tissue), plus the skin.
    mesh = tmp_path / "rest.glb"
    sonovox("mesh", "phantom:4", "--method", "mc", "--all", "--out", mesh)
    rest_nodes, _ = glb_nodes(mesh)
    assert len(rest_nodes) == len(names) - 1
    skin_only = tmp_path / "skin.glb"
    sonovox("pose", "phantom:4", "--pose", "rest", "--skin-only", "--out", skin_only)  # phantom rig implied
    assert len(glb_nodes(skin_only)[0]) == 1


@pytest.mark.parametrize("args,needle,code", [
    (["--rig", "phantom", "--pose", "no_such_pose"], "no_such_pose", 3),
    (["--rig", "no_such_rig.gltf"], "no_such_rig.gltf", 3),
    (["--rig", "phantom", "--breath-model", "lungs"], "--breath-model", 2),
])
def test_pose_bad_input_writes_nothing(tmp_path, args, needle, code):
    out = tmp_path / "p.glb"
    p = sonovox("pose", "phantom:8", *args, "--out", out, check=False)
    assert p.returncode == code and needle in p.stderr, p.stderr
    assert not out.exists() and not leftovers(tmp_path)


def test_pose_austinman_with_builtin_rig_and_pose_names(tmp_path):
    body = austinman("8mm")
    out = tmp_path / "am.glb"
    p = sonovox("pose", body, "--rig", "austinman", "--pose", "rest", "--out", out, "--json")
    stats = json.loads(p.stdout)
    assert stats["layers"][0]["name"] == "skin" and len(stats["layers"]) > 10
    assert len(glb_nodes(out)[0]) == len(stats["layers"])


# ---- a GPU job that outlasts the submit timeout -------------------------------------------------------

def test_timeout_is_a_clean_error_not_a_crash(tmp_path):
    out, labels = tmp_path / "us.png", tmp_path / "labels.png"
    p = sonovox("scan", BODY, "--rig", "phantom", "--pose", "arms_raised_90", "--breath", "0.5", *LIVER_VIEW, *SMALL,
                "--out", out, "--labels", labels, env={"SONOVOX_GPU_TIMEOUT": "0.001"}, check=False)
    assert p.returncode == 9, (p.returncode, p.stderr)
    assert "did not finish within" in p.stderr and "SONOVOX_GPU_TIMEOUT" in p.stderr
    assert not out.exists() and not labels.exists() and not leftovers(tmp_path)
    # The same job with the default timeout succeeds: the error was the setting, not the job.
    sonovox("scan", BODY, "--rig", "phantom", "--pose", "arms_raised_90", "--breath", "0.5", *LIVER_VIEW, *SMALL,
            "--out", out)
    assert out.exists()


def test_timeout_in_batch_leaves_no_half_frame(tmp_path):
    out = tmp_path / "out"
    p = sonovox("batch", BODY, "--rig", "phantom", "--random", "2", "--seed", "1", "--out", out, *SMALL,
                env={"SONOVOX_GPU_TIMEOUT": "0.001"}, check=False)
    assert p.returncode == 9 and "did not finish within" in p.stderr, (p.returncode, p.stderr)
    assert not list((out / "frames").glob("*.json")) and not leftovers(out)


def test_timeout_setting_is_validated(tmp_path):
    p = sonovox("scan", "phantom", *LIVER_VIEW, "--out", tmp_path / "x.png", env={"SONOVOX_GPU_TIMEOUT": "soon"},
                check=False)
    assert p.returncode == 2 and "SONOVOX_GPU_TIMEOUT='soon'" in p.stderr
    assert not (tmp_path / "x.png").exists()
