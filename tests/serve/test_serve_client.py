"""synmov serve through the Python client (serve/python/synmov_serve_client.py): two lockstep
camera clients on the museum, their frames against `synmov replay` of the session's log and
against `synmov render` of the same frames, and requests no client library would send.

Run by CTest (tests/serve/CMakeLists.txt sets SYNMOV_BIN, PYTHONPATH); each server is bounded by
timeouts of a few seconds per call and the session's own frame range.
"""
import hashlib
import os
import pathlib
import subprocess
import threading

import cv2
import grpc
import numpy as np
import pytest

from synmov_serve_client import Client, image_array
from synmov_serve.v1 import serve_pb2 as pb

SIZE = (160, 120)
FRAMES = 4
TOKEN = "t0ken"


def tmp_dir(name):
    d = pathlib.Path(os.environ.get("SYNMOV_TMP", "/tmp/synmov-serve-test")) / name
    d.mkdir(parents=True, exist_ok=True)
    return d


class Server:
    """`synmov serve` on a free loopback port, stopped at the end of the with-block."""

    def __init__(self, *args):
        self.p = subprocess.Popen(
            [os.environ["SYNMOV_BIN"], "serve", "--listen", "127.0.0.1:0", "--token", TOKEN,
             "--size", f"{SIZE[0]}x{SIZE[1]}", "--threads", "2", *map(str, args)],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.p.stdout.readline()
        if "listening on" not in line:
            self.p.kill()
            raise RuntimeError(f"synmov serve did not start: {line} {self.p.stderr.read()}")
        self.address = line.split()[-1]

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        try:
            self.p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.p.kill()
            self.p.wait()
        return False


def synmov(*args):
    p = subprocess.run([os.environ["SYNMOV_BIN"], *map(str, args)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    return p


def test_two_lockstep_clients_get_the_frames_replay_and_render_make():
    work = tmp_dir("lockstep")
    log = work / "session.log"
    views = {"cam_entrance": ["rgb", "depth", "ids"], "cam_modern": ["rgb", "depth", "ids"]}
    got = {}
    errors = []
    with Server(f"--frames", f"0:{FRAMES}", "--wait-clients", "2", "--log", log) as s:
        def watch(camera):
            try:
                c = Client(s.address)
                got[camera] = [f for f in c.frames(camera, views[camera], lockstep=True)]
                c.close()
            except Exception as e:  # noqa: BLE001 - reported below
                errors.append(e)

        ts = [threading.Thread(target=watch, args=(cam,)) for cam in views]
        for t in ts:
            t.start()
        for t in ts:
            t.join(timeout=120)
        assert s.p.wait(timeout=60) == 0
    assert not errors, errors
    for cam in views:
        assert [f.frame for f in got[cam]] == list(range(FRAMES))
        assert got[cam][0].rgb.shape == (SIZE[1], SIZE[0], 3)
        assert got[cam][0].depth.dtype == np.float32
    # The people are there: the entrance camera sees some.
    assert any(f.ids.max() > 0 for f in got["cam_entrance"])

    replay = work / "replay"
    synmov("replay", log, "--out", replay, "--quiet")
    render = work / "render"
    synmov("render", "--frames", f"0:{FRAMES}", "--size", f"{SIZE[0]}x{SIZE[1]}",
           "--cameras", ",".join(views), "--channels", "rgb,depth,instance",
           "--depth-format", "npy", "--out", render, "--quiet")
    for cam in views:
        for f in got[cam]:
            name = f"{f.frame:06d}"
            for folder in (replay, render):
                rgb = cv2.cvtColor(cv2.imread(str(folder / cam / "rgb" / f"{name}.png")),
                                   cv2.COLOR_BGR2RGB)
                assert np.array_equal(rgb, f.rgb), (folder, cam, name)
                depth = np.load(folder / cam / "depth" / f"{name}.npy")
                assert depth.tobytes() == f.depth.tobytes(), (folder, cam, name)
                ids = cv2.imread(str(folder / cam / "instance" / f"{name}.png"),
                                 cv2.IMREAD_UNCHANGED)
                assert np.array_equal(ids, f.ids), (folder, cam, name)


def test_free_running_client_takes_the_newest_frames():
    with Server("--frames", "0:30") as s:
        c = Client(s.address)
        frames = [f.frame for f in c.frames("cam_egypt", ["ids"], lockstep=False)]
        c.close()
    assert frames == sorted(set(frames))  # increasing, never repeated
    assert frames[-1] == 29  # the last one is always delivered


def test_bad_requests_get_their_status_and_the_server_goes_on():
    with Server("--frames", "0:2") as s:
        channel = grpc.insecure_channel(s.address)
        raw = channel.unary_stream("/synmov.serve.v1.Cameras/Subscribe")
        with pytest.raises(grpc.RpcError) as e:
            list(raw(b"\xff\xff\xff\xff garbage", timeout=5))
        assert e.value.code() == grpc.StatusCode.INVALID_ARGUMENT
        huge = pb.SubscribeRequest(camera="x" * (1 << 20), channels=[pb.RGB])
        with pytest.raises(grpc.RpcError) as e:
            list(raw(huge.SerializeToString(), timeout=5))
        assert e.value.code() == grpc.StatusCode.RESOURCE_EXHAUSTED
        c = Client(s.address, token="wrong")
        with pytest.raises(grpc.RpcError) as e:
            c.command_camera("cam_entrance", pan=0.1)
        assert e.value.code() == grpc.StatusCode.UNAUTHENTICATED
        info = Client(s.address).info()
        museum = pathlib.Path(os.environ["SYNMOV_SOURCE_DIR"]) / "scenes" / "museum.json"
        assert info.scene_sha256 == hashlib.sha256(museum.read_bytes()).hexdigest()
        assert [cam.id for cam in info.cameras][:1] == ["cam_entrance"]
        assert (info.cameras[0].width, info.cameras[0].height) == SIZE
        assert (info.first_frame, info.end_frame, info.frame) == (0, 2, -1)
        frames = [f.frame for f in Client(s.address).frames("cam_entrance", ["rgb"])]
        assert frames == [0, 1]
        channel.close()


def test_non_loopback_addresses_need_allow_remote():
    p = subprocess.run([os.environ["SYNMOV_BIN"], "serve", "--listen", "0.0.0.0:0"],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 2
    assert "--allow-remote" in p.stderr


def test_a_ptz_camera_follows_a_driven_person_and_the_session_replays_bit_for_bit():
    """Two camera clients and one character client in lockstep: the character client takes over
    the person cam_entrance sees most of and walks them; a PTZ client keeps that person centred
    (visual servoing on the ids channel, each order for the next frame given before the
    acknowledgement), beside a fixed copy of the camera; the replay of the log reproduces every
    frame of both."""
    import json
    work = tmp_dir("ptz_follow")
    scene = json.loads((pathlib.Path(os.environ["SYNMOV_SOURCE_DIR"]) / "scenes" /
                        "museum.json").read_text())
    cam = next(c for c in scene["cameras"] if c["id"] == "cam_entrance")
    fixed = dict(cam, id="cam_fixed")
    cam["ptz"] = {"pan_deg": [-120, 120], "tilt_deg": [-40, 40], "zoom": [1, 3],
                  "pan_speed_deg": 90, "tilt_speed_deg": 45, "zoom_speed": 1}
    scene["cameras"].append(fixed)
    scene_file = work / "museum_ptz.json"
    scene_file.write_text(json.dumps(scene))
    log = work / "session.log"
    frames = 40
    ptz, still = [], []
    with Server(scene_file, "--frames", f"0:{frames}", "--wait-clients", "2", "--log", log) as s:
        def watch_fixed():
            c = Client(s.address)
            still.extend(c.frames("cam_fixed", ["ids"]))
        t = threading.Thread(target=watch_fixed)
        t.start()
        c = Client(s.address, token=TOKEN)
        sub, stream = c.subscribe("cam_entrance", ["ids", "rgb", "calibration"])
        target = None
        for m in stream:
            f = m.frame
            ids = image_array(f.ids)
            if target is None:
                vals, counts = np.unique(ids[ids > 0], return_counts=True)
                target = int(vals[np.argmax(counts)])
                # The character client: the person walks across the room from frame 1 on.
                r = Client(s.address, token=TOKEN).command_person(
                    target, velocity=(0.6, -0.4), head_yaw=0.3, at_frame=1)
                assert r.frame == 1
            ys, xs = np.nonzero(ids == target)
            k = f.calibration
            ptz.append((f.frame, xs.mean() - k.cx if len(xs) else None, k.pan, m.SerializeToString()))
            if len(xs) and f.frame + 1 < frames:
                pan = np.clip(k.pan - np.arctan((xs.mean() - k.cx) / k.fx), -2.0, 2.0)
                tilt = np.clip(k.tilt - np.arctan((ys.mean() - k.cy) / k.fy), -0.6, 0.6)
                r = c.command_camera("cam_entrance", pan=float(pan), tilt=float(tilt),
                                     at_frame=f.frame + 1)
                assert r.frame == f.frame + 1
            c.ack(sub.subscription, f.frame)
        t.join(timeout=120)
        assert s.p.wait(timeout=60) == 0
    assert len(ptz) == frames and len(still) == frames
    assert any(abs(p[2]) > 0.05 for p in ptz), "the camera never turned"
    # Centred from the second half on, and better than the fixed camera, which it started as.
    late = [abs(p[1]) for p in ptz[frames // 2:] if p[1] is not None]
    assert len(late) == frames - frames // 2, "the followed person left the view"
    fixed_late = []
    for f in still[frames // 2:]:
        xs = np.nonzero(f.ids == target)[1]
        if len(xs):
            fixed_late.append(abs(xs.mean() - (SIZE[0] - 1) / 2))
    print("ptz offset", np.mean(late), "fixed offset", np.mean(fixed_late) if fixed_late else None)
    assert np.mean(late) < 8.0  # pixels, of 160
    assert not fixed_late or np.mean(late) < 0.5 * np.mean(fixed_late)

    replay = work / "replay"
    synmov("replay", log, "--out", replay, "--quiet")
    for frame, _, _, raw in ptz:
        m = pb.ViewMessage.FromString(raw).frame
        name = f"{frame:06d}"
        rgb = cv2.cvtColor(cv2.imread(str(replay / "cam_entrance" / "rgb" / f"{name}.png")),
                           cv2.COLOR_BGR2RGB)
        assert rgb.tobytes() == m.rgb.data, name
        ids = cv2.imread(str(replay / "cam_entrance" / "instance" / f"{name}.png"),
                         cv2.IMREAD_UNCHANGED)
        assert ids.tobytes() == m.ids.data, name
        calib = json.loads((replay / "cam_entrance" / "calibration" / f"{name}.json").read_text())
        k = m.calibration
        assert calib["K"] == [[k.fx, 0.0, k.cx], [0.0, k.fy, k.cy], [0.0, 0.0, 1.0]], name
        assert np.array(calib["R"]).ravel().tolist() == list(k.r), name
        assert calib["t"] == list(k.t), name
    for f in still:
        ids = cv2.imread(str(replay / "cam_fixed" / "instance" / f"{f.frame:06d}.png"),
                         cv2.IMREAD_UNCHANGED)
        assert np.array_equal(ids, f.ids)


def test_replay_refuses_another_scene_and_a_damaged_log():
    work = tmp_dir("replay_refusals")
    log = work / "session.log"
    with Server("--frames", "0:1", "--log", log) as s:
        list(Client(s.address).frames("cam_egypt", ["ids"]))
    lines = log.read_text().splitlines()
    other = work / "other.log"
    other.write_text(lines[0].replace('"scene_sha256":"', '"scene_sha256":"0') + "\n" +
                     "\n".join(lines[1:]) + "\n")
    p = subprocess.run([os.environ["SYNMOV_BIN"], "replay", other, "--out", work / "o"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1
    assert "ran a scene with 0" in p.stderr
    bad = work / "bad.log"
    bad.write_text(lines[0] + "\n" + '{"produced": "x"}\n')
    p = subprocess.run([os.environ["SYNMOV_BIN"], "replay", bad, "--out", work / "o"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1
    assert "bad.log:2: field 'produced'" in p.stderr
    assert not (work / "o").exists()  # refused before any output
