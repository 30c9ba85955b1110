"""`synmov dataset --shard I/N` and `synmov dataset merge`: any split, finished in any order, with
or without the crowd checkpoints of `synmov simulate --checkpoint-every`, gives the one-process
files byte for byte; a missing or damaged shard is named with the command that
redoes it; a rerun shard renders only what is missing; a killed shard leaves only whole files.
Files are compared by their bytes (hashlib), never through synmov's own manifest reader."""
import hashlib
import json
import os
import pathlib
import random
import signal
import subprocess
import time

import pytest

from conftest import synmov_bin

ARGS = ["--frames", "300:306", "--cameras", "cam_entrance,cam_egypt", "--size", "160x120",
        "--format", "all", "--threads", "1", "--quiet"]


def tree(root):
    """Every file under root: relative path -> SHA-256 of its bytes."""
    root = pathlib.Path(root)
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def run(*args, check=True):
    p = subprocess.run([synmov_bin(), *map(str, args)], capture_output=True, text=True)
    if check:
        assert p.returncode == 0, f"synmov {' '.join(map(str, args))}: {p.stderr}"
    return p


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("one") / "d"
    run("dataset", *ARGS, "--out", out)
    files = tree(out)
    # The formats the split must reassemble are all there.
    for name in ["ids.json", "people.csv", "cam_egypt/foot_points.csv", "cam_egypt/mot/gt/gt.txt",
                 "cam_egypt/mot/gt/gt_amodal.txt", "cam_entrance/coco/instances.json",
                 "manifest.sha256"]:
        assert name in files
    assert not (out / ".shards").exists()
    return out, files


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_any_split_finished_in_any_order_gives_the_one_process_bytes(reference, tmp_path, n):
    ref_dir, ref = reference
    out = tmp_path / "d"
    order = list(range(n))
    random.Random(n).shuffle(order)
    for i in order:
        p = run("dataset", *ARGS, "--out", out, "--shard", f"{i}/{n}")
        assert p.returncode == 0
    run("dataset", "merge", out, "--quiet")
    got = tree(out)
    assert (out / "manifest.sha256").read_bytes() == (ref_dir / "manifest.sha256").read_bytes()
    assert got == ref
    # The annotation ids count over the whole dataset, as one process numbers them.
    coco = json.loads((out / "cam_egypt" / "coco" / "instances.json").read_text())
    ids = [a["id"] for a in coco["annotations"]]
    assert ids == sorted(ids) and len(set(ids)) == len(ids)


@pytest.fixture(scope="module")
def checkpoints(tmp_path_factory):
    """`synmov simulate --checkpoint-every 2`: checkpoints of frames 50, 100, .. 300 (25 fps)."""
    out = tmp_path_factory.mktemp("sim") / "s"
    run("simulate", "--duration", "12.2", "--checkpoint-every", "2", "--quiet", "--out", out)
    names = sorted(p.name for p in (out / "checkpoints").iterdir())
    assert names == [f"frame_{f:08d}.ckpt" for f in range(50, 301, 50)]
    return out / "checkpoints"


def test_shards_started_from_checkpoints_give_the_one_process_bytes(reference, checkpoints,
                                                                    tmp_path):
    ref_dir, ref = reference
    out = tmp_path / "d"
    loud = [a for a in ARGS if a != "--quiet"]
    for i in (2, 0, 1):
        p = run("dataset", *loud, "--out", out, "--shard", f"{i}/3", "--checkpoints", checkpoints)
        if i == 0:  # it writes people.csv from frame 0: it starts there, as without checkpoints
            assert "starting from" not in p.stderr and "no checkpoint" not in p.stderr
        else:  # frame 300 (shard 1: items 4 .. 7, frames 302, 303) is the latest before its first
            assert f"starting from {checkpoints / 'frame_00000300.ckpt'} (frame 300)" in p.stderr
    run("dataset", "merge", out, "--quiet")
    assert tree(out) == ref
    # A shard that starts between two checkpoints takes the earlier one and steps on from it.
    p = run("dataset", *[a if a != "300:306" else "280:286" for a in loud], "--out",
            tmp_path / "e", "--shard", "1/2", "--checkpoints", checkpoints)
    assert "frame_00000250.ckpt (frame 250)" in p.stderr


def test_a_damaged_foreign_or_missing_checkpoint_is_an_error_naming_it(checkpoints, tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    good = (checkpoints / "frame_00000300.ckpt").read_bytes()
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 1
    museum = json.loads((pathlib.Path(os.environ["SYNMOV_SOURCE_DIR"]) / "scenes" /
                         "museum.json").read_text())
    museum["seed"] = museum.get("seed", 0) + 1
    other = tmp_path / "other.json"
    other.write_text(json.dumps(museum))
    cases = [(None, good[:1000], "truncated"),
             (None, bytes(flipped), "damaged: the sha256 of its bytes"),
             (other, good, "made for another scene")]
    for k, (scene, data, message) in enumerate(cases):
        (bad / "frame_00000300.ckpt").write_bytes(data)
        out = tmp_path / f"d{k}"
        p = run("dataset", *([scene] if scene else []), *ARGS, "--out", out, "--shard", "1/2",
                "--checkpoints", bad, check=False)
        assert p.returncode == 1, p.stderr
        assert f"checkpoint '{bad / 'frame_00000300.ckpt'}': {message}" in p.stderr, p.stderr
        assert "remove it to start from an earlier one" in p.stderr
        assert not out.exists()  # refused before any output
    p = run("dataset", *ARGS, "--out", tmp_path / "e", "--checkpoints", tmp_path / "none",
            check=False)
    assert p.returncode == 1 and "--checkpoints" in p.stderr and "not a folder" in p.stderr
    assert not (tmp_path / "e").exists()


def test_more_shards_than_images_still_merge_to_the_same_bytes(tmp_path):
    short = [a if a != "300:306" else "300:302" for a in ARGS]  # 4 images
    run("dataset", *short, "--out", tmp_path / "one")
    out = tmp_path / "d"
    for i in reversed(range(5)):  # shard 0 owns none (floor(4 * 1 / 5) = 0)
        run("dataset", *short, "--out", out, "--shard", f"{i}/5")
    run("dataset", "merge", out, "--quiet")
    assert tree(out) == tree(tmp_path / "one")


def test_a_missing_or_damaged_shard_is_named_with_its_command_and_nothing_is_merged(
        reference, tmp_path):
    _, ref = reference
    out = tmp_path / "d"
    for i in (0, 1, 3):
        run("dataset", *ARGS, "--out", out, "--shard", f"{i}/4")
    # Shard 1 owns items 3 .. 5 of 12 (frame-major): frame 2 of cam_egypt, frame 3 of both.
    damaged = out / "cam_entrance" / "mot" / "img1" / "000003.jpg"
    damaged.write_bytes(damaged.read_bytes()[:-10])
    before = tree(out)
    p = run("dataset", "merge", out, check=False)
    assert p.returncode == 1
    assert "2 of 4 shards are not complete" in p.stderr
    assert "shard 1/4: damaged cam_entrance/mot/img1/000003.jpg" in p.stderr
    assert "shard 2/4: never started" in p.stderr
    commands = [line.split("redo: ", 1)[1] for line in p.stderr.splitlines() if "redo: " in line]
    assert len(commands) == 2 and commands[0].endswith("--shard 1/4")
    assert commands[1].endswith("--shard 2/4")
    assert tree(out) == before  # nothing written
    # The named commands, run as printed, complete the dataset.
    for c in commands:
        r = subprocess.run(["bash", "-c", c], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    run("dataset", "merge", out, "--quiet")
    assert tree(out) == ref


def test_a_rerun_shard_renders_only_what_is_missing(reference, tmp_path):
    _, ref = reference
    out = tmp_path / "d"
    shard = ["dataset", *[a for a in ARGS if a != "--quiet"], "--out", out, "--shard", "0/2"]
    first = run(*shard)
    assert "6 images (6 rendered now, 0 found finished)" in first.stdout
    again = run(*shard)
    assert "6 images (0 rendered now, 6 found finished)" in again.stdout
    (out / "cam_egypt" / "cdnet" / "groundtruth" / "gt000002.png").unlink()
    third = run(*shard)
    assert "6 images (1 rendered now, 5 found finished)" in third.stdout
    run("dataset", *ARGS, "--out", out, "--shard", "1/2")
    run("dataset", "merge", out, "--quiet")
    assert tree(out) == ref


def test_a_killed_shard_leaves_whole_files_and_its_rerun_completes_the_bytes(tmp_path):
    longer = [a if a != "300:306" else "300:330" for a in ARGS]
    ref_dir = tmp_path / "one"
    run("dataset", *longer, "--out", ref_dir)
    ref = tree(ref_dir)
    out = tmp_path / "d"
    items = out / ".shards" / "0-of-2" / "items"

    def records():  # finished records; a temporary (".name.tmp-PID.json") is not one
        return [r for r in items.glob("*.json") if not r.name.startswith(".")]

    p = subprocess.Popen([synmov_bin(), "dataset", *longer, "--out", str(out), "--shard", "0/2"])
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(records()) < 3:
        time.sleep(0.01)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    assert not (out / ".shards" / "0-of-2" / "manifest.sha256").exists()
    # Every file under its final name that a record lists is whole (its hash is the record's).
    for rec in records():
        for rel, h in json.loads(rec.read_text())["files"].items():
            assert hashlib.sha256((out / rel).read_bytes()).hexdigest() == h
    done = len(records())
    assert 3 <= done < 30
    r = run("dataset", *[a for a in longer if a != "--quiet"], "--out", out, "--shard", "0/2")
    assert f"30 images ({30 - done} rendered now, {done} found finished)" in r.stdout
    run("dataset", *longer, "--out", out, "--shard", "1/2")
    run("dataset", "merge", out, "--quiet")
    got = tree(out)
    # A temporary of the killed process may remain beside the final files (hidden, never in
    # the manifest); the merge removes none, synmov verify ignores them.
    got = {k: v for k, v in got.items() if ".tmp-" not in k}
    assert got == ref


def test_shards_of_other_options_or_splits_are_refused(tmp_path):
    out = tmp_path / "d"
    run("dataset", *ARGS, "--out", out, "--shard", "0/2")
    other = [a if a != "160x120" else "128x96" for a in ARGS]
    p = run("dataset", *other, "--out", out, "--shard", "0/2", check=False)
    assert p.returncode == 1 and "started with other options (field 'job' differs)" in p.stderr
    run("dataset", *ARGS, "--out", out, "--shard", "1/3")
    p = run("dataset", "merge", out, check=False)
    assert p.returncode == 1 and "shards of different splits (N = 2, 3)" in p.stderr
    # One process into a folder with a sharded run's parts: refused before any output.
    before = tree(out)
    p = run("dataset", *ARGS, "--out", out, check=False)
    assert p.returncode == 1 and "holds shards of a sharded run (0-of-2, 1-of-3)" in p.stderr, p.stderr
    assert tree(out) == before
    for bad in ["2/2", "1", "-1/2", "0/0", "a/b"]:
        p = run("dataset", *ARGS, "--out", tmp_path / "e", "--shard", bad, check=False)
        assert p.returncode == 2 and "--shard" in p.stderr, bad


def test_slurm_plan_without_checkpoints_is_a_job_array_and_a_merge_after_it(tmp_path):
    spec = tmp_path / "plan.json"
    spec.write_text(json.dumps({"out": str(tmp_path / "d"), "frames": "0:50", "shards": 7,
                                "cameras": ["cam_entrance"], "partition": "gpu",
                                "render": {"cpus": 3, "mem": "3G", "time": "01:00:00"}}))
    run("slurm", spec, "--out", tmp_path / "plan")
    render = (tmp_path / "plan" / "render.sbatch").read_text()
    for line in ["#SBATCH --array=0-6", "#SBATCH --cpus-per-task=3", "#SBATCH --mem=3G",
                 "#SBATCH --time=01:00:00", "#SBATCH --partition=gpu", "#SBATCH --requeue"]:
        assert line + "\n" in render
    assert '--shard "${SLURM_ARRAY_TASK_ID}/7"' in render
    merge = (tmp_path / "plan" / "merge.sbatch").read_text()
    assert "#SBATCH --cpus-per-task=1\n#SBATCH --mem=1G\n#SBATCH --time=00:30:00\n" in merge
    assert f"dataset merge {tmp_path / 'd'}" in merge
    submit = (tmp_path / "plan" / "submit.sh").read_text()
    assert "--dependency=afterok:${render}" in submit
    # 50 frames are shorter than one checkpoint interval (10 s, 250 frames): no simulate job.
    assert not (tmp_path / "plan" / "simulate.sbatch").exists()
    assert "--checkpoints" not in render and "simulate" not in submit
    printed = run("slurm", spec).stdout
    assert "#SBATCH --array=0-6" in printed and "afterok" in printed


def test_slurm_plan_simulates_once_and_its_shards_start_from_the_checkpoints(tmp_path):
    spec = tmp_path / "plan.json"
    spec.write_text(json.dumps({"out": str(tmp_path / "d"), "frames": "200:300", "shards": 3,
                                "checkpoint_every": 2,
                                "simulate": {"cpus": 2, "mem": "700M", "time": "00:20:00"}}))
    run("slurm", spec, "--out", tmp_path / "plan")
    simulate = (tmp_path / "plan" / "simulate.sbatch").read_text()
    for line in ["#SBATCH --cpus-per-task=2", "#SBATCH --mem=700M", "#SBATCH --time=00:20:00",
                 "#SBATCH --requeue"]:
        assert line + "\n" in simulate
    # Frames 0 .. 299 at 25 fps: 11.96 s, as the shortest decimal that reads back the same.
    assert (f"simulate --duration 11.96 --checkpoint-every 2 --threads \"${{SLURM_CPUS_PER_TASK:-1}}\""
            f" --quiet --out {tmp_path / 'd.simulate'}\n") in simulate
    render = (tmp_path / "plan" / "render.sbatch").read_text()
    assert f"--checkpoints {tmp_path / 'd.simulate' / 'checkpoints'} " in render
    submit = (tmp_path / "plan" / "submit.sh").read_text().splitlines()
    sim = next(i for i, line in enumerate(submit) if "sbatch --parsable simulate.sbatch" in line)
    ren = next(i for i, line in enumerate(submit) if "render.sbatch" in line)
    mer = next(i for i, line in enumerate(submit) if "merge.sbatch" in line)
    assert sim < ren < mer
    assert "--dependency=afterok:${simulate} render.sbatch" in submit[ren]
    assert "--dependency=afterok:${render} merge.sbatch" in submit[mer]
    # A scene named among the dataset options is the one the simulate job runs too.
    scene = pathlib.Path(os.environ["SYNMOV_SOURCE_DIR"]) / "scenes" / "museum.json"
    spec.write_text(json.dumps({"out": str(tmp_path / "d"), "frames": "200:300",
                                "dataset_args": [str(scene)]}))
    run("slurm", spec, "--out", tmp_path / "plan3")
    assert f"simulate {scene} --duration" in (tmp_path / "plan3" / "simulate.sbatch").read_text()
    assert f" {scene} " in (tmp_path / "plan3" / "render.sbatch").read_text()
    # The plan's scripts, run by hand in order (no Slurm), make the one-process dataset.
    words = ["--frames", "290:293", "--cameras", "cam_entrance", "--size", "96x72",
             "--format", "cdnet", "--threads", "1", "--quiet"]
    spec.write_text(json.dumps({"out": str(tmp_path / "h"), "frames": "290:293", "shards": 2,
                                "cameras": ["cam_entrance"], "size": "96x72", "format": "cdnet",
                                "checkpoint_every": 4, "dataset_args": ["--quiet"]}))
    run("slurm", spec, "--out", tmp_path / "plan2")
    env = dict(os.environ, SLURM_CPUS_PER_TASK="1")
    for script, task in [("simulate", None), ("render", "1"), ("render", "0"), ("merge", None)]:
        if task is not None:
            env["SLURM_ARRAY_TASK_ID"] = task
        r = subprocess.run(["bash", tmp_path / "plan2" / f"{script}.sbatch"], env=env,
                           capture_output=True, text=True)
        assert r.returncode == 0, (script, r.stderr)
    run("dataset", *words, "--out", tmp_path / "one")
    assert tree(tmp_path / "h") == tree(tmp_path / "one")


@pytest.mark.parametrize("spec,message", [
    ({"frames": "0:10"}, "field 'out': missing"),
    ({"out": "d", "shards": 0}, "field 'shards': expected an integer in [1, 1000000]"),
    ({"out": "d", "render": {"mem": "lots"}}, "field 'render.mem': expected Slurm's memory size"),
    ({"out": "d", "render": {"time": "1h"}}, "field 'render.time': expected Slurm's time limit"),
    ({"out": "d", "merge": {"gpus": 1}}, "field 'merge.gpus': unknown field"),
    ({"out": "d", "shard": 3}, "field 'shard': unknown field"),
    ({"out": "d", "frames": "10:5"}, "the dataset options it gives are not valid: --frames"),
    ({"out": "d", "dataset_args": ["--shard", "1/2"]}, "field 'dataset_args': '--shard'"),
    ({"out": "d", "simulate": {"cpus": 0}}, "field 'simulate.cpus': expected an integer"),
    ({"out": "d", "checkpoint_every": -1}, "field 'checkpoint_every': expected seconds"),
    ({"out": "d", "checkpoint_every": "10"}, "field 'checkpoint_every': expected seconds"),
    ({"out": "d", "dataset_args": ["--checkpoints", "c"]},
     "field 'dataset_args': '--checkpoints' is the plan's own"),
    ({"out": "d", "scene": "/nonexistent/scene.json", "frames": "0:300"}, "/nonexistent/scene.json"),
])
def test_slurm_spec_errors_name_the_file_and_the_field(tmp_path, spec, message):
    f = tmp_path / "plan.json"
    f.write_text(json.dumps(spec))
    p = run("slurm", f, check=False)
    assert p.returncode == 1
    assert f"{f}: " in p.stderr and message in p.stderr, p.stderr
