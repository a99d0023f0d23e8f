"""python3 -m hallucinate.bag and examples/rospy_node.py on a bag this test writes from a real CARMEN
log (skipped without ../shared or python3-rosbag): every message copied, the twins' headers and the
CLI's ranges bit for bit; bad bags and arguments fail with one line and write nothing."""
import gzip
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

import hallucinate
from hallucinate import scans
from support import REAL_LOGS, SOURCE_DIR, needs_build, run_cli, same_bits

try:
    import rosbag
    import rospy
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import String
except ImportError as e:  # pragma: no cover
    rosbag = None
    missing_ros = str(e)

LOG = "aces.log"  # 440 scans of 180 beams, "no return" written as 50.0
WEIGHTS = os.path.join(SOURCE_DIR, "weights", "default.safetensors")


def laser_scans(records, range_max):
    """The log's FLASER records as LaserScan messages, stamped with the records' timestamps."""
    angle_min, step, angle_max = scans.flaser_geometry(records.ranges.shape[1])
    for i, (ranges, stamp) in enumerate(zip(records.ranges, records.timestamps)):
        msg = LaserScan()
        msg.header.seq, msg.header.stamp, msg.header.frame_id = i, rospy.Time.from_sec(stamp), "laser"
        msg.angle_min, msg.angle_max, msg.angle_increment = angle_min, angle_max, step
        msg.time_increment, msg.scan_time = 0.0, 0.2
        msg.range_min, msg.range_max = 0.0, range_max
        msg.ranges = ranges.tolist()
        msg.intensities = [float(i % 7)] * 3
        yield msg


def run_bag(*args):
    env = dict(os.environ)
    p = subprocess.run([sys.executable, "-m", "hallucinate.bag", *args], capture_output=True, env=env)
    return p.returncode, p.stderr.decode()


@needs_build
@unittest.skipIf(rosbag is None, "python3-rosbag / python3-sensor-msgs not installed")
class Bag(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        source = os.path.join(REAL_LOGS, LOG + ".gz")
        if not os.path.exists(source):
            raise unittest.SkipTest(f"{source} not found (no ../shared/data/real-scans)")
        if not os.path.exists(WEIGHTS):
            raise unittest.SkipTest("no weights/default.safetensors")
        cls.dir = tempfile.mkdtemp()
        cls.log = os.path.join(cls.dir, LOG)  # the name names its sentinel for the CLI
        with gzip.open(source, "rb") as src, open(cls.log, "wb") as dst:
            shutil.copyfileobj(src, dst)
        cls.records = scans.read_carmen(cls.log)
        # The CLI on the same log: its default --max-range (30 m) is the messages' range_max.
        out = os.path.join(cls.dir, "cli.log")
        status, _, err = run_cli("--weights", WEIGHTS, "-o", out, cls.log)
        assert status == 0, err
        cls.cli = scans.read_carmen(out).ranges
        cls.bag = os.path.join(cls.dir, "in.bag")
        with rosbag.Bag(cls.bag, "w") as bag:
            for i, msg in enumerate(laser_scans(cls.records, 30.0)):
                bag.write("/scan", msg, msg.header.stamp)
                if i % 10 == 0:  # another topic, to be copied untouched
                    bag.write("/note", String(data=f"scan {i}"), msg.header.stamp)
        cls.out = os.path.join(cls.dir, "out.bag")
        cls.status, cls.err = run_bag(cls.bag, cls.out, "--topic", "/scan", "--weights", WEIGHTS,
                                      "--no-return-at", "50")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def read(self, path, **kw):
        with rosbag.Bag(path) as bag:
            return list(bag.read_messages(**kw))

    def test_every_message_is_copied_byte_for_byte(self):
        self.assertEqual(self.status, 0, self.err)
        inputs = self.read(self.bag, raw=True)
        outputs = [m for m in self.read(self.out, raw=True) if m.topic != "/scan_hallucinated"]
        self.assertEqual(len(inputs), len(self.records.ranges) + 44)
        self.assertEqual([(m.topic, m.message[1], m.timestamp) for m in inputs],
                         [(m.topic, m.message[1], m.timestamp) for m in outputs])

    def test_the_twins_have_the_headers_and_the_clis_ranges(self):
        self.assertEqual(self.status, 0, self.err)
        scans_in = self.read(self.bag, topics=["/scan"])
        twins = self.read(self.out, topics=["/scan_hallucinated"])
        self.assertEqual(len(twins), len(scans_in))
        for a, b in zip(scans_in, twins):
            self.assertEqual(a.timestamp, b.timestamp)
            for f in ("header", "angle_min", "angle_max", "angle_increment", "time_increment", "scan_time",
                      "range_min", "range_max", "intensities"):
                self.assertEqual(getattr(a.message, f), getattr(b.message, f), f)
        ours = np.array([m.message.ranges for m in twins], np.float32)
        self.assertTrue(same_bits(ours, self.cli))
        self.assertGreater(np.sum(ours < self.records.ranges), 0)  # it did hallucinate something

    def test_the_rospy_example_gives_the_bags_scans(self):
        spec = importlib.util.spec_from_file_location("rospy_node", os.path.join(SOURCE_DIR, "examples", "rospy_node.py"))
        example = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(example)
        hallucinated = example.HallucinatedScans(hallucinate.load(WEIGHTS))
        twins = self.read(self.out, topics=["/scan_hallucinated"])
        for m, twin in zip(self.read(self.bag, topics=["/scan"]), twins):
            out = hallucinated(m.message)
            self.assertEqual(out.header, m.message.header)
            self.assertTrue(same_bits(out.ranges, twin.message.ranges))

    def test_bad_input_is_one_line_and_no_output(self):
        weights = ["--weights", WEIGHTS]
        text = os.path.join(self.dir, "not_a_bag.bag")
        with open(text, "w") as f:
            f.write("not a bag\n")
        cases = [
            ([self.bag, "X", "--topic", "/lidar", *weights], "no topic /lidar \\(topics: /note, /scan\\)"),
            ([self.bag, "X", "--topic", "/note", *weights], "/note carries std_msgs/String"),
            ([self.bag, "X", "--out-topic", "/note", *weights], "already has a topic /note"),
            ([os.path.join(self.dir, "missing.bag"), "X", *weights], "cannot read the bag"),
            ([text, "X", *weights], "cannot read the bag"),
            ([self.bag, self.bag, *weights], "would overwrite the input"),
            ([self.bag, "X", "--weights", os.path.join(self.dir, "none.safetensors")], "No such file"),
            ([self.bag, "X", "--weights", self.bag], "weights"),
        ]
        for args, message in cases:
            with self.subTest(args=args[2:]):
                target = os.path.join(self.dir, "bad_out.bag")
                args = [target if a == "X" else a for a in args]
                with open(target, "w") as f:
                    f.write("untouched")
                status, err = run_bag(*args)
                self.assertEqual(status, 1)
                self.assertRegex(err, "^hallucinate.bag: .*" + message)
                self.assertEqual(err.count("\n"), 1, err)
                with open(target) as f:
                    self.assertEqual(f.read(), "untouched")
                self.assertEqual([f for f in os.listdir(self.dir) if f.startswith(".hallucinate-")], [])

    def test_a_relative_topic_name_is_resolved_as_a_node_would(self):
        target = os.path.join(self.dir, "relative.bag")
        status, err = run_bag(self.bag, target, "--topic", "scan", "--weights", WEIGHTS, "--no-return-at", "50")
        self.assertEqual(status, 0, err)
        a = [m.message.ranges for m in self.read(target, topics=["/scan_hallucinated"])]
        b = [m.message.ranges for m in self.read(self.out, topics=["/scan_hallucinated"])]
        self.assertTrue(same_bits(np.array(a, np.float32), np.array(b, np.float32)))

    def test_a_laser_that_changes_geometry_is_planned_again(self):
        # Five 180-beam scans, then the same ranges resampled to 361 beams at 0.5 deg, then 180 again.
        mixed, target = os.path.join(self.dir, "mixed.bag"), os.path.join(self.dir, "mixed_out.bag")
        expected = []
        model = hallucinate.load(WEIGHTS)
        with rosbag.Bag(mixed, "w") as bag:
            for i, msg in enumerate(laser_scans(self.records, 30.0)):
                if i == 15:
                    break
                if 5 <= i < 10:
                    fine = np.repeat(np.asarray(msg.ranges, np.float32), 2)
                    msg.ranges = np.append(fine, fine[-1]).tolist()
                    _, msg.angle_increment, msg.angle_max = scans.flaser_geometry(361)
                h = hallucinate.Hallucinator(model, angle_min=msg.angle_min, angle_increment=msg.angle_increment,
                                             count=len(msg.ranges), range_min=msg.range_min,
                                             range_max=msg.range_max, angle_max=msg.angle_max)
                expected.append(h.process(np.asarray(msg.ranges, np.float32)))
                bag.write("/scan", msg, msg.header.stamp)
        status, err = run_bag(mixed, target, "--weights", WEIGHTS)
        self.assertEqual(status, 0, err)
        twins = [np.asarray(m.message.ranges, np.float32) for m in self.read(target, topics=["/scan_hallucinated"])]
        self.assertEqual([len(t) for t in twins], [180] * 5 + [361] * 5 + [180] * 5)
        for i, (t, e) in enumerate(zip(twins, expected)):
            self.assertTrue(same_bits(t, e), f"scan {i}")

    def test_a_geometry_the_model_cannot_serve_fails_the_whole_bag(self):
        narrow = os.path.join(self.dir, "narrow.bag")
        with rosbag.Bag(narrow, "w") as bag:
            for msg in laser_scans(self.records, 30.0):
                msg.ranges = msg.ranges[:60]
                msg.angle_max = msg.angle_min + 59 * msg.angle_increment
                bag.write("/scan", msg, msg.header.stamp)
                break
        target = os.path.join(self.dir, "narrow_out.bag")
        status, err = run_bag(narrow, target, "--weights", WEIGHTS)
        self.assertEqual(status, 1)
        self.assertRegex(err, "^hallucinate.bag: .*/scan at .* fewer than one window")
        self.assertFalse(os.path.exists(target))


if __name__ == "__main__":
    unittest.main()
