"""python3 -m hallucinate.recording IN.bag OUT_DIR ...: a ROS 1 bag of a drive as a recording for
fine-tuning (docs/finetune.md): the folder hallucinate-label reads.

One frame per depth image (at most --rate per second): the image, the laser scan nearest in time
(within --max-skew seconds, else the frame is dropped) and the laser's pose in the map at the image's
time. That pose is the robot's, interpolated between the two pose messages around the image (frames
outside the poses, or between two more than --max-pose-gap seconds apart, are dropped), moved by the
laser's mount on the robot (--laser-x, --laser-y, --laser-yaw). Times are the messages' header stamps
(the bag's time where a stamp is zero).

- Scans: sensor_msgs/LaserScan; one geometry for the whole drive (a negative angle_increment is
  turned round). Each range is sanitised as REP 117 reads it: a finite range in [range_min,
  range_max) is kept, one at or beyond range_max (or +inf) is no return (+inf), anything else (NaN,
  -inf, below range_min) a dropout (NaN).
- Depth: sensor_msgs/Image, 32FC1 (metres) or 16UC1 / mono16 (millimetres, 0 = no reading), either
  byte order; its intrinsics from the first sensor_msgs/CameraInfo (K), which must be the images' size.
  Images are read twice (their times, then the kept ones), so a long drive is not held in memory.
- Poses: the robot's pose in the map frame, from geometry_msgs/PoseStamped, PoseWithCovarianceStamped
  (amcl_pose) or nav_msgs/Odometry (any message with .pose.pose or .pose).
- The camera's mount (height above the floor, pitch down, yaw, x, y in the laser's frame), its valid
  depth range and the laser's mount on the robot are not in most bags' messages: they are options.

Errors are one line and exit status 1; OUT_DIR is then not written. OUT_DIR must not exist yet.
Needs Debian's python3-rosbag.
"""
import argparse
import bisect
import math
import os
import shutil
import struct
import sys
import tempfile
from typing import List, NamedTuple, Optional

import numpy as np

__all__ = ["CameraMount", "LaserMount", "RecordingError", "recording_from_bag", "main"]


class RecordingError(Exception):
    """A bag this command cannot turn into a recording; the message is one line."""


class LaserMount(NamedTuple):
    """The laser in the robot's frame (the frame its poses are of): poses.npy is the laser's pose."""
    x: float = 0.0  # metres ahead of the robot's origin
    y: float = 0.0  # metres left of it
    yaw: float = 0.0  # radians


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


def _pose(msg, where):
    p = msg.pose.pose if hasattr(msg.pose, "pose") else msg.pose
    q = p.orientation
    # The yaw of any non-zero quaternion (it need not be of unit length).
    norm = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z
    x, y = p.position.x, p.position.y
    if not (norm > 0 and all(math.isfinite(v) for v in (x, y, norm))):
        raise RecordingError(f"{where}: pose ({x}, {y}) with orientation ({q.x}, {q.y}, {q.z}, {q.w}): need finite "
                             "metres and a non-zero quaternion")
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z)
    return x, y, yaw


def _interpolated(times, poses, t, max_gap):
    i = bisect.bisect_left(times, t)
    if i < len(times) and times[i] == t:
        return poses[i]
    if i == 0 or i == len(times) or times[i] - times[i - 1] > max_gap:
        return None
    (x0, y0, a0), (x1, y1, a1) = poses[i - 1], poses[i]
    w = (t - times[i - 1]) / (times[i] - times[i - 1])
    turn = math.remainder(a1 - a0, 2.0 * math.pi)  # the shorter way round
    return x0 + w * (x1 - x0), y0 + w * (y1 - y0), math.remainder(a0 + w * turn, 2.0 * math.pi)


def _laser_pose(robot, laser):
    x, y, yaw = robot
    c, s = math.cos(yaw), math.sin(yaw)
    return x + c * laser.x - s * laser.y, y + s * laser.x + c * laser.y, math.remainder(yaw + laser.yaw, 2.0 * math.pi)


def recording_from_bag(bag_path: str, out_dir: str, mount: CameraMount, scan_topic: str = "/scan",
                       depth_topic: str = "/camera/depth/image_raw",
                       info_topic: str = "/camera/depth/camera_info", pose_topic: str = "/amcl_pose",
                       rate: Optional[float] = None, max_skew: float = 0.05, laser: LaserMount = LaserMount(),
                       max_pose_gap: float = 1.0) -> dict:
    """Writes the recording of `bag_path` to `out_dir` (which must not exist); returns what it wrote
    and dropped. Raises RecordingError (one line) and writes nothing on any failure."""
    try:
        import genpy
        import rosbag
    except ImportError as e:
        raise RecordingError(f"python3-rosbag is not installed ({e})") from None
    if os.path.lexists(out_dir):
        raise RecordingError(f"{out_dir}: already exists; give a new folder")
    if not (mount.depth_max > mount.depth_min > 0) or math.isnan(mount.depth_max):
        raise RecordingError(f"depth range [{mount.depth_min}, {mount.depth_max}] m: need 0 < min < max")
    if not all(math.isfinite(v) for v in tuple(mount)[:5] + tuple(laser)) or mount.height <= 0:
        raise RecordingError(f"camera mount {tuple(mount)[:5]}, laser mount {tuple(laser)}: every value finite, "
                             "the camera's height above 0")
    if rate is not None and not (rate > 0 and math.isfinite(rate)):
        raise RecordingError(f"--rate {rate}: frames per second above 0")
    if not (max_skew >= 0 and math.isfinite(max_skew)) or not max_pose_gap > 0:
        raise RecordingError(f"--max-skew {max_skew}, --max-pose-gap {max_pose_gap}: seconds, at least 0 and above 0")
    if len({scan_topic, depth_topic, info_topic, pose_topic}) != 4:
        raise RecordingError(f"the scan, depth, camera info and pose topics must differ: {scan_topic}, {depth_topic}, "
                             f"{info_topic}, {pose_topic}")
    unreadable = (rosbag.ROSBagException, genpy.DeserializationError, struct.error, OSError, RuntimeError, ValueError,
                  EOFError)
    try:
        bag = rosbag.Bag(bag_path)
    except unreadable as e:
        raise RecordingError(f"{bag_path}: cannot read the bag: {e}") from None
    scans_t: List[float] = []
    scans: List[np.ndarray] = []
    images = []  # (stamp, index in the bag's order, width, height)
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
        try:
            # Pass 1: scans, poses, the camera's intrinsics and the images' times.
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
                    images.append((stamp, len(images), msg.width, msg.height))
                elif topic == info_topic:
                    if info is None:
                        info = msg
                else:
                    if not hasattr(msg, "pose"):
                        raise RecordingError(f"{bag_path}: {pose_topic} carries {topics[pose_topic].msg_type}, "
                                             "which has no pose")
                    poses.append(_pose(msg, f"{bag_path}: {pose_topic} at {stamp:.6f} s"))
                    poses_t.append(stamp)
        except unreadable as e:
            raise RecordingError(f"{bag_path}: cannot read the bag: {e}") from None
        if not scans or not images or not poses:
            raise RecordingError(f"{bag_path}: needs scans, depth images and poses; has {len(scans)}, {len(images)}, "
                                 f"{len(poses)}")
        if info is None:
            raise RecordingError(f"{bag_path}: no message on {info_topic}")
        angle_min, increment, beams, range_max = geometry
        if not (increment != 0 and all(math.isfinite(v) for v in (angle_min, increment, range_max)) and range_max > 0):
            raise RecordingError(f"{bag_path}: {scan_topic}: angle_min {angle_min}, angle_increment {increment}, "
                                 f"range_max {range_max}")
        if increment < 0:  # a laser that scans clockwise: the same beams counter-clockwise, as the grid runs
            angle_min, increment = angle_min + (beams - 1) * increment, -increment
            scans = [r[::-1].copy() for r in scans]
        # A bag is in the order it was written; the stamps need not be.
        order = sorted(range(len(scans_t)), key=scans_t.__getitem__)
        scans_t, scans = [scans_t[i] for i in order], [scans[i] for i in order]
        order = sorted(range(len(poses_t)), key=poses_t.__getitem__)
        poses_t, poses = [poses_t[i] for i in order], [poses[i] for i in order]
        images.sort()
        width, height = images[0][2], images[0][3]
        k = info.K
        if (info.width, info.height) != (width, height) or width < 1 or height < 1 or \
                not (k[0] > 0 and k[4] > 0 and all(math.isfinite(v) for v in (k[0], k[2], k[4], k[5]))):
            raise RecordingError(f"{bag_path}: {info_topic} is {info.width}x{info.height} with fx {k[0]}, fy {k[4]}, "
                                 f"cx {k[2]}, cy {k[5]}; the images are {width}x{height}")
        chosen = {}  # index in the bag's order -> frame
        frames_scans, frames_poses, times = [], [], []
        dropped = {"skew": 0, "pose": 0, "rate": 0}
        for stamp, index, w, h in images:
            if (w, h) != (width, height):
                raise RecordingError(f"{bag_path}: {depth_topic} at {stamp:.6f} s: {w}x{h}, the first image "
                                     f"{width}x{height}")
            if rate is not None and times and stamp - times[-1] < 1.0 / rate - 1e-9:
                dropped["rate"] += 1
                continue
            i = bisect.bisect_left(scans_t, stamp)
            near = min((j for j in (i - 1, i) if 0 <= j < len(scans_t)), key=lambda j: abs(scans_t[j] - stamp))
            if abs(scans_t[near] - stamp) > max_skew:
                dropped["skew"] += 1
                continue
            pose = _interpolated(poses_t, poses, stamp, max_pose_gap)
            if pose is None:
                dropped["pose"] += 1
                continue
            chosen[index] = len(times)
            frames_scans.append(scans[near])
            frames_poses.append(_laser_pose(pose, laser))
            times.append(stamp)
        if not times:
            raise RecordingError(f"{bag_path}: no frame kept (dropped: {dropped['skew']} with no scan within "
                                 f"{max_skew} s, {dropped['pose']} outside the poses or in a gap of more than "
                                 f"{max_pose_gap} s, {dropped['rate']} by --rate)")
        span = times[-1] - times[0]
        keys = [("frames", len(times)), ("rate_hz", (len(times) - 1) / span if span > 0 else (rate or 1.0)),
                ("laser_angle_min", angle_min), ("laser_angle_increment", increment), ("laser_beams", beams),
                ("laser_range_max", range_max), ("depth_width", width), ("depth_height", height),
                ("fx", k[0]), ("fy", k[4]), ("cx", k[2]), ("cy", k[5]),
                ("camera_height", mount.height), ("camera_pitch", mount.pitch), ("camera_yaw", mount.yaw),
                ("camera_x", mount.x), ("camera_y", mount.y), ("depth_min", mount.depth_min),
                ("depth_max", mount.depth_max)]
        tmp = None
        try:
            tmp = tempfile.mkdtemp(prefix=".hallucinate-recording-", dir=os.path.dirname(os.path.abspath(out_dir)))
            with open(os.path.join(tmp, "recording.txt"), "w") as f:
                f.write(f"# hallucinate recording (docs/finetune.md), from {os.path.basename(bag_path)}\n")
                for key, value in keys:
                    f.write(f"{key} {value if isinstance(value, int) else repr(float(value))}\n")
            np.save(os.path.join(tmp, "scans.npy"), np.stack(frames_scans).astype(np.float32))
            np.save(os.path.join(tmp, "poses.npy"), np.asarray(frames_poses, dtype=np.float32))
            # Pass 2: the kept images, decoded straight into the file.
            depth = np.lib.format.open_memmap(os.path.join(tmp, "depth.npy"), mode="w+", dtype=np.float32,
                                              shape=(len(times), width * height))
            index = 0
            for _, msg, t in bag.read_messages(topics=[depth_topic]):
                if index in chosen:
                    depth[chosen[index]] = _depth_metres(msg, f"{bag_path}: {depth_topic} at {_stamp(msg, t):.6f} s")
                index += 1
            depth.flush()
            del depth
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o777 & ~umask)  # mkdtemp's folder is the owner's alone; a recording is not
            os.rename(tmp, out_dir)
            tmp = None
        except unreadable as e:
            what = getattr(e, "strerror", None) or str(e)
            raise RecordingError(f"{out_dir}: cannot write the recording: {what}") from None
        finally:
            if tmp is not None:
                shutil.rmtree(tmp, ignore_errors=True)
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
    p.add_argument("--max-pose-gap", type=float, default=1.0,
                   help="seconds between the two poses an image's pose is interpolated from (default 1)")
    p.add_argument("--laser-x", type=float, default=0.0, help="metres the laser is ahead of the robot's origin (default 0)")
    p.add_argument("--laser-y", type=float, default=0.0, help="metres left of it (default 0)")
    p.add_argument("--laser-yaw", type=float, default=0.0, help="radians the laser is turned on the robot (default 0)")
    a = p.parse_args(argv)
    mount = CameraMount(a.camera_height, a.camera_pitch, a.camera_yaw, a.camera_x, a.camera_y, a.depth_min,
                        a.depth_max)
    try:
        r = recording_from_bag(a.input, a.output, mount, a.scan_topic, a.depth_topic, a.camera_info_topic,
                               a.pose_topic, a.rate, a.max_skew, LaserMount(a.laser_x, a.laser_y, a.laser_yaw),
                               a.max_pose_gap)
    except RecordingError as e:
        print(f"python3 -m hallucinate.recording: {e}", file=sys.stderr)
        return 1
    d = r["dropped"]
    print(f"{a.output}: {r['frames']} frames over {r['seconds']:.1f} s (dropped: {d['skew']} with no scan within "
          f"{a.max_skew} s, {d['pose']} without a pose, {d['rate']} by --rate)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
