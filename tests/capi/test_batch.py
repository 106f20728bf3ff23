"""Tests of `sonovox batch` (run by ctest with Debian's python3 + pytest; needs only the standard library).

Small frames (64 lines, 128x128 px) keep each run to a few seconds; the path is the same as full frames."""
import json
import os
import signal
import struct
import subprocess
import time
import zlib
from pathlib import Path

import pytest

SONOVOX = os.environ.get("SONOVOX_CLI", "sonovox")
SMALL = ["--lines", "64", "--samples", "256", "--image", "128,128"]
REGIONS = {"abdomen", "flank", "chest", "neck", "thigh"}


def run(*args, check=True):
    p = subprocess.run([SONOVOX, "batch", *map(str, args)], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def read_png_gray(path):
    """(width, height, rows) of an 8-bit grayscale PNG, decoded with zlib and the PNG row filters."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat = 8, b""
    w = h = None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, color = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and color == 0, "8-bit gray"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    rows, prev = [], bytearray(w)
    for y in range(h):
        f, line = raw[y * (w + 1)], bytearray(raw[y * (w + 1) + 1:(y + 1) * (w + 1)])
        for x in range(w):
            a = line[x - 1] if x else 0
            b, c = prev[x], (prev[x - 1] if x else 0)
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, rows


def plan_file(tmp_path, n=4):
    lines = []
    for i in range(n):
        frame = {"probe": {"type": "convex", "depth_mm": 150 + 5 * i, "lines": 64, "samples": 256,
                           "image_size": [128, 96]},
                 "placement": {"position_mm": [250, -70 + 10 * i, 1150], "beam": [-1, 0, 0], "lateral": [0, 0, 1],
                               "snap_to_skin": True},
                 "seed": 100 + i}
        if i == 1:
            frame["id"] = "liver_b"
        lines.append(json.dumps(frame))
    p = tmp_path / "plan.jsonl"
    p.write_text("\n".join(lines) + "\n\n")
    return p


def index_of(out, name="index.json"):
    return json.loads((Path(out) / name).read_text())


def test_plan_run_writes_every_frame(tmp_path):
    out = tmp_path / "out"
    run("phantom", "--plan", plan_file(tmp_path), "--out", out)
    idx = index_of(out)
    assert idx["complete"] and idx["rendered_this_run"] == 4 and idx["skipped_finished"] == 0
    ids = [f["id"] for f in idx["frames"]]
    assert ids == ["000000", "liver_b", "000002", "000003"]
    for k, f in enumerate(idx["frames"]):
        rec = json.loads((out / f["record"]).read_text())
        assert rec["seed"] == 100 + k and rec["probe"]["depth_mm"] == 150 + 5 * k
        assert rec["pose"] == "rest" and rec["breath_phase"] == 0
        assert rec["probe_frame"]["position_mm"][0] < 250, "snapped onto the skin"
        w, h, img = read_png_gray(out / f["image"])
        lw, lh, lab = read_png_gray(out / f["labels"])
        assert (w, h) == (lw, lh) == (128, 96)
        assert sum(v != 0 for row in img for v in row) > w * h // 5, "a real fan"
        assert any(v == 108 for row in lab for v in row), "the liver is in view"
    leftovers = [p.name for p in (out / "frames").iterdir() if ".tmp." in p.name]
    assert not leftovers


def test_resume_skips_finished_frames_and_ignores_partial_files(tmp_path):
    out = tmp_path / "out"
    plan = plan_file(tmp_path)
    run("phantom", "--plan", plan, "--out", out)
    frames = out / "frames"
    # Simulate a run killed during frames 2 and 3: their records never appeared, a temporary was left.
    (frames / "000002.json").unlink()
    (frames / "000003.json").unlink()
    (frames / "000003.png").unlink()
    (frames / "000003.png.tmp.99999.0").write_bytes(b"partial")
    before = {p: (frames / p).stat().st_mtime_ns for p in ("000000.png", "000000.json", "liver_b_labels.png")}
    time.sleep(0.05)
    refused = run("phantom", "--plan", plan, "--out", out, check=False)
    assert refused.returncode == 2 and "--resume" in refused.stderr
    run("phantom", "--plan", plan, "--out", out, "--resume")
    idx = index_of(out)
    assert idx["complete"] and idx["rendered_this_run"] == 2 and idx["skipped_finished"] == 2
    assert {p: (frames / p).stat().st_mtime_ns for p in before} == before, "finished frames are not redone"
    assert (frames / "000002.json").exists() and (frames / "000003.png").exists()
    # A resumed run with a different plan is refused.
    other = tmp_path / "other.jsonl"
    other.write_text(plan.read_text().replace('"seed": 100', '"seed": 555'))
    p = run("phantom", "--plan", other, "--out", out, "--resume", check=False)
    assert p.returncode == 2 and "another plan" in p.stderr


def test_resume_after_a_real_kill(tmp_path):
    out = tmp_path / "out"
    args = [SONOVOX, "batch", "phantom", "--random", "8", "--seed", "5", "--out", str(out), *SMALL]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if len(list((out / "frames").glob("*.json"))) >= 2:
            break
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    finished = {p.name: p.stat().st_mtime_ns for p in (out / "frames").glob("*.json")}
    assert finished, "the run got at least one frame done before the kill"
    run("phantom", "--random", "8", "--seed", "5", "--out", out, "--resume", *SMALL)
    idx = index_of(out)
    assert idx["complete"] and len(idx["frames"]) == 8
    assert idx["skipped_finished"] == len(finished) and idx["rendered_this_run"] == 8 - len(finished)
    assert {n: (out / "frames" / n).stat().st_mtime_ns for n in finished} == finished


def test_shards_cover_the_plan_exactly_once_and_match_one_run(tmp_path):
    whole, split = tmp_path / "whole", tmp_path / "split"
    run("phantom", "--random", "7", "--seed", "3", "--out", whole, *SMALL)
    for i in range(3):
        run("phantom", "--random", "7", "--seed", "3", "--out", split, "--shard", f"{i}/3", *SMALL)
    seen = []
    for i in range(3):
        idx = index_of(split, f"index-{i}-of-3.json")
        assert idx["complete"] and idx["shard"] == [i, 3]
        assert all(f["index"] % 3 == i for f in idx["frames"])
        seen += [f["id"] for f in idx["frames"]]
    assert sorted(seen) == sorted(f["id"] for f in index_of(whole)["frames"]) and len(seen) == len(set(seen)) == 7
    for name in seen:  # the same frames, bit for bit, whichever machine made them
        a = json.loads((whole / "frames" / f"{name}.json").read_text())
        b = json.loads((split / "frames" / f"{name}.json").read_text())
        assert a["spec"] == b["spec"]
        assert (whole / "frames" / f"{name}.png").read_bytes() == (split / "frames" / f"{name}.png").read_bytes()


def test_random_frames_lie_in_sensible_regions(tmp_path):
    out = tmp_path / "out"
    run("phantom", "--random", "20", "--seed", "11", "--out", out, *SMALL)
    regions, types = set(), {}
    for f in index_of(out)["frames"]:
        rec = json.loads((out / f["record"]).read_text())
        region = rec["spec"]["region"]
        regions.add(region)
        types.setdefault(region, set()).add(rec["probe"]["type"])
        _, _, lab = read_png_gray(out / f["labels"])
        tissue = sum(v != 0 for row in lab for v in row)
        assert tissue > 128 * 128 // 10, f"frame {f['id']} ({region}) shows tissue"
    assert regions <= REGIONS and len(regions) >= 4
    assert types.get("neck", {"linear"}) == {"linear"} and types.get("chest", {"phased"}) == {"phased"}


@pytest.mark.parametrize("args,needle", [
    (["--random", "3", "--seed", "1", "--shard", "3/3"], "--shard"),
    (["--random", "3"], "--seed"),
    (["--random", "3", "--seed", "1", "--plan", "x.jsonl"], "usage"),
])
def test_bad_arguments(tmp_path, args, needle):
    p = run("phantom", *args, "--out", tmp_path / "o", check=False)
    assert p.returncode == 2 and needle in p.stderr


def test_bad_plan_names_the_line(tmp_path):
    plan = tmp_path / "bad.jsonl"
    good = '{"placement": {"position_mm": [250, -70, 1150], "beam": [-1, 0, 0], "lateral": [0, 0, 1]}}'
    plan.write_text(good + "\n" + good.replace("placement", "placment") + "\n")
    p = run("phantom", "--plan", plan, "--out", tmp_path / "o", check=False)
    assert p.returncode == 2 and "bad.jsonl:2" in p.stderr and "placment" in p.stderr
