"""python3 -m hallucinate.recording IN.bag OUT_DIR ...: a ROS 1 bag of a drive as a recording for
fine-tuning (docs/finetune.md): the folder hallucinate-label reads.

One frame per depth image (at most --rate per second): the image, the laser scan nearest in time
(within --max-skew seconds, else the frame is dropped) and the robot's pose in the map at the image's
time, interpolated between the two pose messages around it (frames outside the poses are dropped).
Times are the messages' header stamps (the bag's time where a stamp is zero).

- Scans: sensor_msgs/LaserScan; one geometry for the whole drive. Each range is sanitised as REP 117
  reads it: a finite range in [range_min, range_max) is kept, one at or beyond range_max (or +inf) is
  no return (+inf), anything else (NaN, -inf, below range_min) a dropout (NaN).
- Depth: sensor_msgs/Image, 32FC1 (metres) or 16UC1 / mono16 (millimetres, 0 = no reading), either
  byte order; its intrinsics from the first sensor_msgs/CameraInfo (K) of the same size.
- Poses: the robot's pose in the map frame, from geometry_msgs/PoseStamped, PoseWithCovarianceStamped
  (amcl_pose) or nav_msgs/Odometry (any message with .pose.pose or .pose).
- The camera's mount on the robot (height above the floor, pitch down, yaw, x, y in the laser's frame)
  and its valid depth range are not in most bags' messages: they are options.

Errors are one line and exit status 1; OUT_DIR is then not written. OUT_DIR must not exist yet.
Needs Debian's python3-rosbag.
"""
import argparse
import bisect
import math
import os
import shutil
import sys
import tempfile
from typing import List, NamedTuple, Optional

import numpy as np

__all__ = ["CameraMount", "RecordingError", "recording_from_bag", "main"]


class RecordingError(Exception):
    """A bag this command cannot turn into a recording; the message is one line."""


class CameraMount(NamedTuple):
    height: float  # metres above the floor
    pitch: float  # radians, > 0 looks down
    yaw: float = 0.0  # radians in the laser's frame, 0 = straight ahead
    x: float = 0.0  # metres in the laser's frame
    y: float = 0.0
    depth_min: float = 0.5  # metres: the camera's valid depth range
    depth_max: float = 4.0


def _stamp(msg, t):
    s = getattr(getattr(msg, "header", None), "stamp", None)
    return s.to_sec() if s is not None and (s.secs or s.nsecs) else t.to_sec()


def _sanitised(msg):
    r = np.asarray(msg.ranges, dtype=np.float64)
    out = np.full(r.shape, np.nan, dtype=np.float32)
    with np.errstate(invalid="ignore"):
        valid = np.isfinite(r) & (r >= msg.range_min) & (r < msg.range_max)
        out[valid] = r[valid]
        out[(r >= msg.range_max) & ~np.isnan(r)] = np.inf
    return out


def _depth_metres(msg, where):
    kinds = {"32FC1": ("f4", 1.0), "16UC1": ("u2", 0.001), "mono16": ("u2", 0.001)}
    if msg.encoding not in kinds:
        raise RecordingError(f"{where}: depth encoding {msg.encoding!r}; expected one of {', '.join(kinds)}")
    kind, scale = kinds[msg.encoding]
    dtype = np.dtype(kind).newbyteorder(">" if msg.is_bigendian else "<")
    if msg.step < msg.width * dtype.itemsize or len(msg.data) < msg.step * msg.height:
        raise RecordingError(f"{where}: a {msg.width}x{msg.height} image with step {msg.step} and "
                             f"{len(msg.data)} bytes of data")
    rows = np.frombuffer(bytes(msg.data[:msg.step * msg.height]), dtype=np.uint8).reshape(msg.height, msg.step)
    image = rows[:, :msg.width * dtype.itemsize].copy().view(dtype).reshape(msg.height, msg.width)
    metres = image.astype(np.float32) * np.float32(scale)
    if kind == "u2":
        metres[image == 0] = np.nan
    return metres.reshape(-1)


def _pose(msg):
    p = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
    q = p.orientation
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    return p.position.x, p.position.y, yaw


def _interpolated(times, poses, t):
    i = bisect.bisect_left(times, t)
    if i < len(times) and times[i] == t:
        return poses[i]
    if i == 0 or i == len(times):
        return None
    (x0, y0, a0), (x1, y1, a1) = poses[i - 1], poses[i]
    w = (t - times[i - 1]) / (times[i] - times[i - 1])
    turn = math.remainder(a1 - a0, 2.0 * math.pi)  # the shorter way round
    return x0 + w * (x1 - x0), y0 + w * (y1 - y0), math.remainder(a0 + w * turn, 2.0 * math.pi)


def recording_from_bag(bag_path: str, out_dir: str, mount: CameraMount, scan_topic: str = "/scan",
                       depth_topic: str = "/camera/depth/image_raw",
                       info_topic: str = "/camera/depth/camera_info", pose_topic: str = "/amcl_pose",
                       rate: Optional[float] = None, max_skew: float = 0.05) -> dict:
    """Writes the recording of `bag_path` to `out_dir` (which must not exist); returns what it wrote
    and dropped. Raises RecordingError (one line) and writes nothing on any failure."""
    try:
        import rosbag
    except ImportError as e:
        raise RecordingError(f"python3-rosbag is not installed ({e})") from None
    if os.path.exists(out_dir):
        raise RecordingError(f"{out_dir}: already exists; give a new folder")
    if not (mount.depth_max > mount.depth_min > 0):
        raise RecordingError(f"depth range [{mount.depth_min}, {mount.depth_max}] m: need 0 < min < max")
    if not all(math.isfinite(v) for v in mount) or mount.height <= 0:
        raise RecordingError(f"camera mount {tuple(mount)}: every value finite, the height above 0")
    if rate is not None and not rate > 0:
        raise RecordingError(f"--rate {rate}: frames per second above 0")
    try:
        bag = rosbag.Bag(bag_path)
    except (OSError, rosbag.ROSBagException) as e:
        raise RecordingError(f"{bag_path}: cannot read the bag: {e}") from None
    scans_t: List[float] = []
    scans: List[np.ndarray] = []
    images = []
    info = None
    poses_t: List[float] = []
    poses = []
    geometry = None
    with bag:
        topics = bag.get_type_and_topic_info().topics
        for topic, what in ((scan_topic, "scans"), (depth_topic, "depth images"), (info_topic, "camera info"),
                            (pose_topic, "poses")):
            if topic not in topics:
                raise RecordingError(f"{bag_path}: no topic {topic} for the {what} (topics: "
                                     f"{', '.join(sorted(topics)) or 'none'})")
        for topic, want in ((scan_topic, "sensor_msgs/LaserScan"), (depth_topic, "sensor_msgs/Image"),
                            (info_topic, "sensor_msgs/CameraInfo")):
            if topics[topic].msg_type != want:
                raise RecordingError(f"{bag_path}: {topic} carries {topics[topic].msg_type}, not {want}")
        for topic, msg, t in bag.read_messages(topics=[scan_topic, depth_topic, info_topic, pose_topic]):
            stamp = _stamp(msg, t)
            if topic == scan_topic:
                g = (msg.angle_min, msg.angle_increment, len(msg.ranges), msg.range_max)
                if geometry is None:
                    geometry = g
                elif g != geometry:
                    raise RecordingError(f"{bag_path}: {scan_topic} at {stamp:.6f} s: the laser's geometry changed "
                                         f"(angle_min, increment, beams, range_max {g} after {geometry})")
                scans_t.append(stamp)
                scans.append(_sanitised(msg))
            elif topic == depth_topic:
                images.append((stamp, msg))
            elif topic == info_topic:
                if info is None:
                    info = msg
            else:
                try:
                    poses.append(_pose(msg))
                except AttributeError:
                    raise RecordingError(f"{bag_path}: {pose_topic} carries {topics[pose_topic].msg_type}, "
                                         "which has no pose") from None
                poses_t.append(stamp)
    if not scans or not images or not poses:
        raise RecordingError(f"{bag_path}: needs scans, depth images and poses; has {len(scans)}, {len(images)}, "
                             f"{len(poses)}")
    if info is None:
        raise RecordingError(f"{bag_path}: no message on {info_topic}")
    # A bag is in the order it was written; the stamps need not be.
    order = sorted(range(len(scans_t)), key=scans_t.__getitem__)
    scans_t, scans = [scans_t[i] for i in order], [scans[i] for i in order]
    order = sorted(range(len(poses_t)), key=poses_t.__getitem__)
    poses_t, poses = [poses_t[i] for i in order], [poses[i] for i in order]
    images.sort(key=lambda e: e[0])
    width, height = images[0][1].width, images[0][1].height
    if (info.width, info.height) != (width, height) or not (info.K[0] > 0 and info.K[4] > 0):
        raise RecordingError(f"{bag_path}: {info_topic} is {info.width}x{info.height} with fx {info.K[0]}, "
                             f"fy {info.K[4]}; the images are {width}x{height}")
    frames_scans, frames_depth, frames_poses, times = [], [], [], []
    dropped = {"skew": 0, "pose": 0, "rate": 0}
    for stamp, msg in images:
        where = f"{bag_path}: {depth_topic} at {stamp:.6f} s"
        if (msg.width, msg.height) != (width, height):
            raise RecordingError(f"{where}: {msg.width}x{msg.height}, the first image {width}x{height}")
        if rate is not None and times and stamp - times[-1] < 1.0 / rate - 1e-9:
            dropped["rate"] += 1
            continue
        i = bisect.bisect_left(scans_t, stamp)
        near = min((j for j in (i - 1, i) if 0 <= j < len(scans_t)), key=lambda j: abs(scans_t[j] - stamp))
        if abs(scans_t[near] - stamp) > max_skew:
            dropped["skew"] += 1
            continue
        pose = _interpolated(poses_t, poses, stamp)
        if pose is None:
            dropped["pose"] += 1
            continue
        frames_scans.append(scans[near])
        frames_depth.append(_depth_metres(msg, where))
        frames_poses.append(pose)
        times.append(stamp)
    if not times:
        raise RecordingError(f"{bag_path}: no frame kept (dropped: {dropped['skew']} with no scan within "
                             f"{max_skew} s, {dropped['pose']} outside the poses, {dropped['rate']} by --rate)")
    span = times[-1] - times[0]
    keys = [("frames", len(times)), ("rate_hz", (len(times) - 1) / span if span > 0 else (rate or 1.0)),
            ("laser_angle_min", geometry[0]), ("laser_angle_increment", geometry[1]), ("laser_beams", geometry[2]),
            ("laser_range_max", geometry[3]), ("depth_width", width), ("depth_height", height),
            ("fx", info.K[0]), ("fy", info.K[4]), ("cx", info.K[2]), ("cy", info.K[5]),
            ("camera_height", mount.height), ("camera_pitch", mount.pitch), ("camera_yaw", mount.yaw),
            ("camera_x", mount.x), ("camera_y", mount.y), ("depth_min", mount.depth_min),
            ("depth_max", mount.depth_max)]
    parent = os.path.dirname(os.path.abspath(out_dir))
    tmp = tempfile.mkdtemp(prefix=".hallucinate-recording-", dir=parent)
    try:
        with open(os.path.join(tmp, "recording.txt"), "w") as f:
            f.write(f"# hallucinate recording (docs/finetune.md), from {os.path.basename(bag_path)}\n")
            for key, value in keys:
                f.write(f"{key} {value if isinstance(value, int) else repr(float(value))}\n")
        np.save(os.path.join(tmp, "scans.npy"), np.stack(frames_scans).astype(np.float32))
        np.save(os.path.join(tmp, "depth.npy"), np.stack(frames_depth).astype(np.float32))
        np.save(os.path.join(tmp, "poses.npy"), np.asarray(frames_poses, dtype=np.float32))
        os.rename(tmp, out_dir)
    except OSError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise RecordingError(f"{out_dir}: cannot write the recording: {e.strerror}") from None
    return {"frames": len(times), "seconds": span, "dropped": dropped}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m hallucinate.recording", description=__doc__.split("\n\n")[0])
    p.add_argument("input", metavar="IN.bag")
    p.add_argument("output", metavar="OUT_DIR")
    p.add_argument("--scan-topic", default="/scan")
    p.add_argument("--depth-topic", default="/camera/depth/image_raw")
    p.add_argument("--camera-info-topic", default="/camera/depth/camera_info")
    p.add_argument("--pose-topic", default="/amcl_pose", help="the robot's pose in the map (default /amcl_pose)")
    p.add_argument("--camera-height", type=float, required=True, help="metres above the floor")
    p.add_argument("--camera-pitch", type=float, required=True, help="radians, > 0 looks down")
    p.add_argument("--camera-yaw", type=float, default=0.0, help="radians in the laser's frame (default 0)")
    p.add_argument("--camera-x", type=float, default=0.0, help="metres ahead of the laser (default 0)")
    p.add_argument("--camera-y", type=float, default=0.0, help="metres left of the laser (default 0)")
    p.add_argument("--depth-min", type=float, default=0.5, help="the camera's nearest valid depth (default 0.5 m)")
    p.add_argument("--depth-max", type=float, default=4.0, help="its farthest trusted depth (default 4 m)")
    p.add_argument("--rate", type=float, help="at most this many frames per second (default: every image)")
    p.add_argument("--max-skew", type=float, default=0.05, help="seconds between an image and its scan (default 0.05)")
    a = p.parse_args(argv)
    mount = CameraMount(a.camera_height, a.camera_pitch, a.camera_yaw, a.camera_x, a.camera_y, a.depth_min,
                        a.depth_max)
    try:
        r = recording_from_bag(a.input, a.output, mount, a.scan_topic, a.depth_topic, a.camera_info_topic,
                               a.pose_topic, a.rate, a.max_skew)
    except RecordingError as e:
        print(f"python3 -m hallucinate.recording: {e}", file=sys.stderr)
        return 1
    d = r["dropped"]
    print(f"{a.output}: {r['frames']} frames over {r['seconds']:.1f} s (dropped: {d['skew']} with no scan within "
          f"{a.max_skew} s, {d['pose']} outside the poses, {d['rate']} by --rate)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
