"""python3 -m hallucinate.recording on bags this test writes (skipped without python3-rosbag): each
frame's scan is the one nearest the depth image (before or after it), sanitised as REP 117 reads it,
a clockwise laser turned round; the depth is the image in metres (32FC1, and 16UC1 big-endian
millimetres with 0 as no reading); the pose is the laser's: the robot's interpolated at the image's
time (the yaw the short way round through +-pi) moved by the laser's mount; the order is the header
stamps', not the bag's; frames without a scan within --max-skew or a pose are dropped, --rate thins
them; every recording.txt key is checked and hallucinate-label reads what it wrote (with
--accumulate, the poses too); bad bags, damaged ones and bad arguments fail with one line and write
nothing."""
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

from support import needs_build

try:
    import rosbag
    import rospy
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from sensor_msgs.msg import CameraInfo, Image, LaserScan
except ImportError as e:  # pragma: no cover
    rosbag = None
    missing_ros = str(e)

LABEL = os.environ.get("HALLUCINATE_LABEL", "")
BEAMS, STEP = 541, math.radians(0.5)
RANGE_MIN, RANGE_MAX = 0.05, 29.5
W, H = 8, 6
MOUNT = ["--camera-height", "1.0", "--camera-pitch", "0.26"]


def scan_ranges(i):
    """Scan i: a room at 2-6 m with every kind of reading REP 117 has."""
    r = 2.0 + 4.0 * (np.arange(BEAMS) % 50) / 50.0 + 0.01 * i
    r[3], r[4], r[5], r[6], r[7], r[8] = math.inf, math.nan, 40.0, RANGE_MAX, 0.01, -math.inf
    return r


def sanitised(r):
    out = np.full(BEAMS, np.nan, dtype=np.float32)
    for j, v in enumerate(r):
        if math.isfinite(v) and RANGE_MIN <= v < RANGE_MAX:
            out[j] = np.float32(v)
        elif v >= RANGE_MAX:  # +inf too
            out[j] = np.inf
    return out


def pose_at(t):
    """The robot drives along a line and turns through +-pi at t = 1.5 s."""
    return 0.4 * t, -0.2 * t, math.remainder(math.pi - 0.3 + 0.2 * t, 2 * math.pi)


def depth_image(k):
    return (0.5 + 0.1 * np.arange(W * H, dtype=np.float32).reshape(H, W) + 0.01 * k).astype(np.float32)


def write_bag(path, encoding="32FC1", bigendian=False, skip_scans=(), info_size=(W, H), extra_topic=None,
              offset=-1e-4, clockwise=False, reversed_bag_time=False, change_geometry=False):
    """Images at 5 Hz, `offset` from 0.05 s after a scan; with `clockwise` the laser's beams come in
    the other order (a negative angle_increment); with `reversed_bag_time` every message is written
    at a bag time running backwards, so only the header stamps give the order."""
    def when(t):
        return rospy.Time.from_sec(100 + (3.5 - t if reversed_bag_time else t))
    with rosbag.Bag(path, "w") as bag:
        # Scans at 10 Hz for 3 s, none within skip_scans: an image whose scan is missing has none
        # within 0.05 s.
        for i in range(31):
            t = 0.1 * i
            if any(lo <= t <= hi for lo, hi in skip_scans):
                continue
            m = LaserScan()
            m.header.stamp, m.header.frame_id = rospy.Time.from_sec(100 + t), "laser"
            m.angle_min, m.angle_increment = -math.radians(135), STEP
            if clockwise:
                m.angle_min, m.angle_increment = math.radians(135), -STEP
            m.angle_max = m.angle_min + (BEAMS - 1) * m.angle_increment
            m.range_min, m.range_max = RANGE_MIN, RANGE_MAX
            m.ranges = (scan_ranges(i)[::-1] if clockwise else scan_ranges(i)).tolist()
            if change_geometry and i == 20:
                m.ranges = m.ranges[:-1]
            bag.write("/scan", m, when(t))
        # Poses at 4 Hz from 0.25 s to 2.75 s: images before or after them have no pose.
        for j in range(11):
            t = 0.25 + 0.25 * j
            p = PoseWithCovarianceStamped()
            p.header.stamp, p.header.frame_id = rospy.Time.from_sec(100 + t), "map"
            x, y, yaw = pose_at(t)
            p.pose.pose.position.x, p.pose.pose.position.y = x, y
            p.pose.pose.orientation.z, p.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            bag.write("/amcl_pose", p, when(t))
        info = CameraInfo()
        info.width, info.height = info_size
        info.K = [40.0, 0, 3.5, 0, 41.0, 2.5, 0, 0, 1]
        bag.write("/camera/depth/camera_info", info, rospy.Time.from_sec(100))
        # Images at 5 Hz, just under 0.05 s after a scan: 0.15, 0.35, ... 2.95 s, less 0.1 ms.
        for k in range(15):
            t = 0.15 + 0.2 * k
            img = Image()
            img.header.stamp = rospy.Time.from_sec(100 + t + offset)
            img.width, img.height, img.encoding, img.is_bigendian = W, H, encoding, int(bigendian)
            d = depth_image(k)
            if encoding == "32FC1":
                data = d.astype(">f4" if bigendian else "<f4")
            else:
                mm = np.round(d * 1000).astype(np.uint16)
                mm[0, 0] = 0  # no reading
                data = mm.astype(">u2" if bigendian else "<u2")
            img.step = W * data.itemsize + 4  # rows padded: the step is honoured
            rows = np.zeros((H, img.step), dtype=np.uint8)
            rows[:, :W * data.itemsize] = data.view(np.uint8).reshape(H, -1)
            img.data = rows.tobytes()
            bag.write("/camera/depth/image_raw", img, when(t))
        if extra_topic:
            bag.write(extra_topic[0], extra_topic[1], rospy.Time.from_sec(100))


def run_recording(*args):
    p = subprocess.run([sys.executable, "-m", "hallucinate.recording", *args], capture_output=True)
    return p.returncode, p.stdout.decode(), p.stderr.decode()


@needs_build
@unittest.skipIf(rosbag is None, "python3-rosbag / python3-sensor-msgs / python3-geometry-msgs not installed")
class Recording(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, self.dir)

    def path(self, name):
        return os.path.join(self.dir, name)

    def expected_frames(self, rate=None, removed=None, offset=-1e-4):
        """The images kept: at most `rate` per second, the scan 0.0499 s away (the other is 0.0501
        s away, beyond --max-skew 0.05) not `removed`, and poses on both sides."""
        kept, last = [], None
        for k in range(15):
            stamp = 0.15 + 0.2 * k + offset
            if rate and last is not None and stamp - last < 1 / rate - 1e-9:
                continue
            nearer = 0.1 + 0.2 * k if offset < 0 else 0.2 + 0.2 * k
            if removed and removed[0] <= nearer <= removed[1]:
                continue
            if not 0.25 <= stamp <= 2.75:
                continue
            kept.append(k)
            last = stamp
        return kept

    def test_frames_scans_depth_poses(self):
        write_bag(self.path("drive.bag"), skip_scans=[(1.95, 2.25)])
        status, out, err = run_recording(self.path("drive.bag"), self.path("rec"), *MOUNT, "--camera-yaw", "0.1",
                                         "--camera-x", "0.05", "--camera-y", "-0.02", "--depth-max", "3.5",
                                         "--laser-x", "0.25", "--laser-y", "0.1", "--laser-yaw", "0.3")
        self.assertEqual(status, 0, err)
        kept = self.expected_frames(removed=(1.95, 2.25))
        self.assertEqual(kept, [1, 2, 3, 4, 5, 6, 7, 8, 9, 11, 12, 13])  # 0, 14: no pose; 10: no scan
        self.assertIn(f"{len(kept)} frames", out)
        scans = np.load(self.path("rec/scans.npy"))
        depth = np.load(self.path("rec/depth.npy"))
        poses = np.load(self.path("rec/poses.npy"))
        self.assertEqual((scans.shape, depth.shape, poses.shape), ((len(kept), BEAMS), (len(kept), W * H), (len(kept), 3)))
        for f, k in enumerate(kept):
            t = 0.15 + 0.2 * k
            scan = 1 + 2 * k  # the one 0.0499 s before
            np.testing.assert_array_equal(scans[f], sanitised(scan_ranges(scan)))
            np.testing.assert_array_equal(depth[f], depth_image(k).reshape(-1))
            # The laser's pose: the robot's, moved by the laser's mount (0.25, 0.1) m and 0.3 rad.
            x, y, yaw = pose_at(t - 1e-4)
            lx = x + math.cos(yaw) * 0.25 - math.sin(yaw) * 0.1
            ly = y + math.sin(yaw) * 0.25 + math.cos(yaw) * 0.1
            self.assertAlmostEqual(float(poses[f, 0]), lx, places=5)
            self.assertAlmostEqual(float(poses[f, 1]), ly, places=5)
            self.assertAlmostEqual(math.remainder(float(poses[f, 2]) - yaw - 0.3, 2 * math.pi), 0.0, places=5)
        with open(self.path("rec/recording.txt")) as f:
            text = dict(line.split() for line in f if not line.startswith("#"))
        want = {"frames": len(kept), "laser_beams": BEAMS, "depth_width": W, "depth_height": H}
        for key, value in want.items():
            self.assertEqual(text[key], str(value), key)  # counts as integers, as the parser reads them
        stamps = [0.15 + 0.2 * k - 1e-4 for k in kept]
        want = {"fx": 40.0, "fy": 41.0, "cx": 3.5, "cy": 2.5, "camera_height": 1.0, "camera_pitch": 0.26,
                "camera_yaw": 0.1, "camera_x": 0.05, "camera_y": -0.02, "depth_min": 0.5, "depth_max": 3.5,
                "laser_angle_min": -math.radians(135), "laser_angle_increment": STEP, "laser_range_max": RANGE_MAX,
                "rate_hz": (len(kept) - 1) / (stamps[-1] - stamps[0])}
        self.assertEqual(len(text), 19)
        for key, value in want.items():
            self.assertAlmostEqual(float(text[key]), value, places=6, msg=key)
        if LABEL:  # the labeller reads it: the format hallucinate-label parses
            p = subprocess.run([LABEL, self.path("rec"), "--out", self.path("labels")], capture_output=True, text=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            self.assertIn(f"frames {len(kept)}", p.stdout)
            # With --accumulate it reads the poses and maps the drive; this tiny camera sees no beam's
            # whole way out, so the map labels nothing, which is the error after the map is built.
            p = subprocess.run([LABEL, self.path("rec"), "--out", self.path("labels_map"), "--accumulate", "2"],
                               capture_output=True, text=True)
            self.assertTrue(p.returncode == 0 or "nothing to train on" in p.stderr, p.stderr)

    def test_millimetres_big_endian_rate_clockwise_and_stamps(self):
        # Images just before a scan (the later one is nearer), a clockwise laser, bag times backwards.
        write_bag(self.path("mm.bag"), encoding="16UC1", bigendian=True, offset=1e-4, clockwise=True,
                  reversed_bag_time=True)
        status, _, err = run_recording(self.path("mm.bag"), self.path("rec"), *MOUNT, "--rate", "2")
        self.assertEqual(status, 0, err)
        kept = self.expected_frames(rate=2, offset=1e-4)
        self.assertEqual(kept, [1, 4, 7, 10])  # 13: just after the last pose
        depth = np.load(self.path("rec/depth.npy"))
        scans = np.load(self.path("rec/scans.npy"))
        poses = np.load(self.path("rec/poses.npy"))
        self.assertEqual(depth.shape[0], len(kept))
        with open(self.path("rec/recording.txt")) as f:
            text = dict(line.split() for line in f if not line.startswith("#"))
        # A LaserScan's angles are float32: turned round, the first beam is 135 deg less 540 float32 steps.
        self.assertAlmostEqual(float(text["laser_angle_min"]), -math.radians(135), places=6)
        self.assertAlmostEqual(float(text["laser_angle_increment"]), STEP, places=7)
        for f, k in enumerate(kept):
            np.testing.assert_array_equal(scans[f], sanitised(scan_ranges(2 + 2 * k)))  # the one 0.0499 s after
            x, y, _ = pose_at(0.15 + 0.2 * k + 1e-4)
            self.assertAlmostEqual(float(poses[f, 0]), x, places=5)
            self.assertAlmostEqual(float(poses[f, 1]), y, places=5)
            want = np.round(depth_image(k) * 1000).astype(np.uint16).astype(np.float32) * np.float32(0.001)
            want[0, 0] = np.nan
            np.testing.assert_array_equal(depth[f], want.reshape(-1))

    def test_refusals_write_nothing(self):
        write_bag(self.path("drive.bag"))
        write_bag(self.path("rgb.bag"), encoding="rgb8")
        write_bag(self.path("info.bag"), info_size=(W + 1, H))
        write_bag(self.path("geometry.bag"), change_geometry=True)
        scan = LaserScan()
        scan.ranges = [1.0]
        write_bag(self.path("wrong_pose.bag"), extra_topic=("/odom", scan))
        with open(self.path("drive.bag"), "rb") as f:
            data = bytearray(f.read())
        with open(self.path("damaged.bag"), "wb") as f:
            f.write(data[:len(data) // 2])  # cut off in the middle: no index, half a chunk
        os.mkdir(self.path("exists"))
        cases = [
            ([self.path("drive.bag"), self.path("a"), *MOUNT, "--pose-topic", "/odom"], "no topic /odom for the poses"),
            ([self.path("drive.bag"), self.path("exists"), *MOUNT], "already exists"),
            ([self.path("rgb.bag"), self.path("b"), *MOUNT], "depth encoding 'rgb8'"),
            ([self.path("info.bag"), self.path("c"), *MOUNT], "the images are 8x6"),
            ([self.path("drive.bag"), self.path("d"), *MOUNT, "--depth-min", "5"], "need 0 < min < max"),
            ([self.path("drive.bag"), self.path("e"), "--camera-height", "nan", "--camera-pitch", "0"], "every value finite"),
            ([self.path("drive.bag"), self.path("f"), *MOUNT, "--max-skew", "0.001"], "no frame kept"),
            ([self.path("missing.bag"), self.path("g"), *MOUNT], "cannot read the bag"),
            ([self.path("damaged.bag"), self.path("h"), *MOUNT], "cannot read the bag"),
            ([self.path("geometry.bag"), self.path("i"), *MOUNT], "the laser's geometry changed"),
            ([self.path("wrong_pose.bag"), self.path("j"), *MOUNT, "--pose-topic", "/odom"], "which has no pose"),
            ([self.path("drive.bag"), self.path("k"), *MOUNT, "--max-skew", "nan"], "--max-skew nan"),
            ([self.path("drive.bag"), self.path("l"), *MOUNT, "--max-pose-gap", "0.1"], "no frame kept"),
            ([self.path("drive.bag"), self.path("m"), *MOUNT, "--pose-topic", "/scan"], "must differ"),
            ([self.path("drive.bag"), os.path.join(self.path("no_such_folder"), "rec"), *MOUNT], "cannot write"),
            ([self.path("drive.bag"), os.path.join(self.path("drive.bag"), "rec"), *MOUNT], "cannot write"),
        ]
        for args, words in cases:
            status, _, err = run_recording(*args)
            self.assertEqual(status, 1, args)
            self.assertEqual(err.count("\n"), 1, err)
            self.assertIn(words, err)
            self.assertTrue(err.startswith("python3 -m hallucinate.recording: "), err)
        self.assertEqual(sorted(os.listdir(self.dir)),
                         ["damaged.bag", "drive.bag", "exists", "geometry.bag", "info.bag", "rgb.bag", "wrong_pose.bag"])
        self.assertEqual(os.listdir(self.path("exists")), [])


if __name__ == "__main__":
    unittest.main()
