"""The bag command against the nodes: hallucinate_node (tools/ros/) and examples/rospy_node.py, run
under a roscore on the scans of a real CARMEN log, must publish exactly the ranges
`python3 -m hallucinate.bag` writes for the same scans with the node's options. Skipped without ../shared, python3-rospy, roscore or the
node (built when libroscpp-dev is installed)."""
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
import unittest

import numpy as np

from support import needs_build, same_bits
import test_bag

NODE = os.environ.get("HALLUCINATE_ROS_NODE", "")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@needs_build
@unittest.skipIf(test_bag.rosbag is None, "python3-rosbag / python3-rospy not installed")
@unittest.skipUnless(NODE and os.path.exists(NODE), "hallucinate_node not built (needs libroscpp-dev)")
@unittest.skipUnless(shutil.which("roscore"), "no roscore (apt-get install ros-core)")
class AgainstTheCppNode(test_bag.Bag):
    """test_bag.Bag's bag and CLI run, without its tests (see the end of this file)."""

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.processes = []
        port = free_port()
        os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1", ROS_HOSTNAME="127.0.0.1",
                          ROS_HOME=os.path.join(cls.dir, "ros_home"))
        log = open(os.path.join(cls.dir, "ros.log"), "w")
        cls.processes.append(subprocess.Popen(["roscore", "-p", str(port)], stdout=log, stderr=subprocess.STDOUT))
        import rosgraph
        deadline = time.time() + 30
        while not rosgraph.is_master_online() and time.time() < deadline:
            time.sleep(0.2)
        cls.processes.append(subprocess.Popen([NODE, f"_weights:={test_bag.WEIGHTS}", "_mode:=fused"], stdout=log,
                                              stderr=subprocess.STDOUT))
        # The bag command with the node's options: REP 117, no sentinels named.
        cls.node_options_out = os.path.join(cls.dir, "node_options.bag")
        status, err = test_bag.run_bag(cls.bag, cls.node_options_out, "--weights", test_bag.WEIGHTS)
        assert status == 0, err

    @classmethod
    def tearDownClass(cls):
        for p in reversed(cls.processes):
            p.terminate()
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        super().tearDownClass()

    def test_both_nodes_publish_the_bag_commands_ranges(self):
        import rospy
        from sensor_msgs.msg import LaserScan
        # The rospy example beside the C++ node, under its own name and output topic.
        example = os.path.join(test_bag.SOURCE_DIR, "examples", "rospy_node.py")
        log = open(os.path.join(self.dir, "rospy_node.log"), "w")
        self.processes.append(subprocess.Popen([sys.executable, example, f"_weights:={test_bag.WEIGHTS}",
                                                "__name:=hallucinate_py", "scan_hallucinated:=/scan_py"],
                                               stdout=log, stderr=subprocess.STDOUT))
        rospy.init_node("hallucinate_bag_test", anonymous=True, disable_signals=True)
        replies, arrived = {"/scan_hallucinated": [], "/scan_py": []}, threading.Condition()

        def on_reply(msg, topic):  # in order: rospy renumbers header.seq
            with arrived:
                replies[topic].append(msg)
                arrived.notify_all()

        subs = [rospy.Subscriber(t, LaserScan, on_reply, callback_args=t, queue_size=1000) for t in replies]
        pub = rospy.Publisher("/scan", LaserScan, queue_size=1000)
        deadline = time.time() + 60
        while (pub.get_num_connections() < 2 or min(s.get_num_connections() for s in subs) == 0) and \
                time.time() < deadline:
            time.sleep(0.1)
        self.assertEqual(pub.get_num_connections(), 2, "the two nodes did not both subscribe to /scan")
        inputs = self.read(self.bag, topics=["/scan"])
        for i, m in enumerate(inputs):  # one at a time: the nodes' queues hold 10
            pub.publish(m.message)
            with arrived:
                self.assertTrue(arrived.wait_for(lambda: min(len(r) for r in replies.values()) > i, timeout=10),
                                f"no reply to scan {i}: {[len(r) for r in replies.values()]}")
        for s in subs:
            s.unregister()
        pub.unregister()
        expected = self.read(self.node_options_out, topics=["/scan_hallucinated"])
        self.assertEqual(len(expected), len(inputs))
        for topic, got in replies.items():
            for i, (e, g) in enumerate(zip(expected, got)):
                self.assertEqual(g.header.stamp, e.message.header.stamp)
                self.assertEqual(g.header.frame_id, e.message.header.frame_id)
                self.assertTrue(same_bits(g.ranges, e.message.ranges), f"{topic}: scan {i}")
        # And the node's options give what the sentinel-aware run gave (50 m is beyond range_max).
        theirs = np.array([m.message.ranges for m in self.read(self.out, topics=["/scan_hallucinated"])], np.float32)
        self.assertTrue(same_bits(np.array([e.message.ranges for e in expected], np.float32), theirs))


# Only the node test runs from this file; the bag's own tests run from test_bag.py.
for _name in [n for n in dir(test_bag.Bag) if n.startswith("test_")]:
    setattr(AgainstTheCppNode, _name, None)

if __name__ == "__main__":
    unittest.main()
