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
        frames = [f.frame for f in Client(s.address).frames("cam_entrance", ["rgb"])]
        assert frames == [0, 1]
        channel.close()


def test_non_loopback_addresses_need_allow_remote():
    p = subprocess.run([os.environ["SYNMOV_BIN"], "serve", "--listen", "0.0.0.0:0"],
                       capture_output=True, text=True, timeout=30)
    assert p.returncode == 2
    assert "--allow-remote" in p.stderr
