"""A small client of `synmov serve` (docs/serve.md): frames as numpy arrays.

    from synmov_serve_client import Client
    c = Client("127.0.0.1:50051", token="secret")
    for frame in c.frames("cam_entrance", ["rgb", "depth", "ids"], lockstep=True):
        frame.rgb    # numpy uint8 (H, W, 3)
        frame.depth  # numpy float32 (H, W), metres
        frame.ids    # numpy uint16 (H, W)
        # lockstep: the world waits until this generator asks for the next frame (the
        # acknowledgement is sent then), so the work done here is never skipped

The stubs (synmov_serve.v1) are generated at build time into <build>/serve/python; both that
folder and serve/python must be on sys.path. Needs python3-grpcio, python3-protobuf, numpy.
"""

import dataclasses
from typing import Dict, Iterator, List, Optional

import grpc
import numpy as np

from synmov_serve.v1 import serve_pb2 as pb
from synmov_serve.v1 import serve_pb2_grpc as pbg

CHANNELS = {"rgb": pb.RGB, "depth": pb.DEPTH, "ids": pb.IDS, "labels": pb.LABELS,
            "calibration": pb.CALIBRATION}
_DTYPES = {pb.UINT8: np.dtype("<u1"), pb.UINT16: np.dtype("<u2"), pb.FLOAT32: np.dtype("<f4")}
# Frames are a few MB: gRPC's default 4 MB receive limit is too small for 640x480 with depth.
MAX_MESSAGE_BYTES = 512 * 1024 * 1024


def image_array(img: "pb.Image") -> np.ndarray:
    """The numpy array of a protocol Image (a read-only view of the message's bytes)."""
    a = np.frombuffer(img.data, dtype=_DTYPES[img.dtype])
    shape = (img.height, img.width) if img.channels == 1 else (img.height, img.width, img.channels)
    return a.reshape(shape)


@dataclasses.dataclass
class Frame:
    frame: int
    time: float
    camera: str
    rgb: Optional[np.ndarray] = None
    depth: Optional[np.ndarray] = None
    ids: Optional[np.ndarray] = None
    labels: Optional[np.ndarray] = None
    calibration: Optional[Dict] = None
    raw: Optional[bytes] = None  # the Frame message as received (for hashing)


def to_frame(m: "pb.Frame") -> Frame:
    f = Frame(frame=m.frame, time=m.time, camera=m.camera)
    for name in ("rgb", "depth", "ids", "labels"):
        if m.HasField(name):
            setattr(f, name, image_array(getattr(m, name)))
    if m.HasField("calibration"):
        k = m.calibration
        f.calibration = {
            "K": np.array([[k.fx, 0, k.cx], [0, k.fy, k.cy], [0, 0, 1]]),
            "R": np.array(k.r).reshape(3, 3), "t": np.array(k.t),
            "distortion": np.array(k.distortion), "pan": k.pan, "tilt": k.tilt,
            "zoom": k.zoom, "moved": k.moved}
    return f


class Client:
    def __init__(self, address: str, token: Optional[str] = None):
        self.channel = grpc.insecure_channel(address, options=[
            ("grpc.max_receive_message_length", MAX_MESSAGE_BYTES)])
        self.cameras = pbg.CamerasStub(self.channel)
        self.characters = pbg.CharactersStub(self.channel)
        self.metadata = [("synmov-token", token)] if token else []

    def close(self):
        self.channel.close()

    def info(self) -> "pb.Info":
        return self.cameras.GetInfo(pb.InfoRequest(), timeout=10)

    def subscribe(self, camera: str, channels: List[str], lockstep: bool = True):
        """The raw stream: the Subscribed message, then ViewMessages."""
        req = pb.SubscribeRequest(camera=camera, channels=[CHANNELS[c] for c in channels],
                                  mode=pb.LOCKSTEP if lockstep else pb.FREE_RUN)
        stream = self.cameras.Subscribe(req)
        first = next(stream)
        if first.WhichOneof("kind") != "subscribed":
            raise RuntimeError("server did not start the stream with Subscribed")
        return first.subscribed, stream

    def frames(self, camera: str, channels: List[str], lockstep: bool = True,
               keep_raw: bool = False) -> Iterator[Frame]:
        """Every frame of a view; in lockstep each is acknowledged when the next is asked for."""
        sub, stream = self.subscribe(camera, channels, lockstep)
        for m in stream:
            f = to_frame(m.frame)
            if keep_raw:
                f.raw = m.frame.SerializeToString()
            yield f
            if lockstep:
                self.ack(sub.subscription, f.frame)

    def ack(self, subscription: int, frame: int):
        self.cameras.Ack(pb.AckRequest(subscription=subscription, frame=frame), timeout=10)

    def command_camera(self, camera: str, pan=None, tilt=None, zoom=None,
                       at_frame=None) -> "pb.CommandReply":
        req = pb.CameraCommand(camera=camera)
        if pan is not None:
            req.pan = pan
        if tilt is not None:
            req.tilt = tilt
        if zoom is not None:
            req.zoom = zoom
        if at_frame is not None:
            req.at_frame = at_frame
        return self.cameras.CommandCamera(req, metadata=self.metadata, timeout=10)

    def command_person(self, person: int, goal=None, velocity=None, release=False,
                       head_yaw=None, head_pitch=None, torso_yaw=None,
                       at_frame=None) -> "pb.CommandReply":
        req = pb.PersonCommand(id=person)
        if release:
            req.kind = pb.PersonCommand.RELEASE
        elif velocity is not None:
            req.kind = pb.PersonCommand.VELOCITY
            req.x, req.y = velocity
        else:
            req.kind = pb.PersonCommand.GOAL
            req.x, req.y = goal
        for k, v in (("head_yaw", head_yaw), ("head_pitch", head_pitch), ("torso_yaw", torso_yaw),
                     ("at_frame", at_frame)):
            if v is not None:
                setattr(req, k, v)
        return self.characters.CommandPerson(req, metadata=self.metadata, timeout=10)
