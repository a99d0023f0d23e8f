#!/usr/bin/env python3
"""hallucinate_node in rospy: LaserScan on `scan` in, the hallucinated scan on `scan_hallucinated` out,
same header and geometry. /usr/bin/python3 examples/rospy_node.py _weights:=W _mode:=fused|raw _overlap:=-1"""
import copy

import numpy as np
import rospy
from sensor_msgs.msg import LaserScan

import hallucinate
from hallucinate.weights import default_weights


class HallucinatedScans:
    """msg -> its hallucinated copy; the windows are planned once per laser geometry."""

    def __init__(self, model, **options):
        self.model, self.options, self.planned = model, options, {}

    def __call__(self, msg):
        g = (msg.angle_min, msg.angle_max, msg.angle_increment, msg.range_min, msg.range_max, len(msg.ranges))
        if g not in self.planned:  # ValueError: a geometry the model cannot serve
            self.planned[g] = hallucinate.Hallucinator.from_scan(self.model, msg, **self.options)
        out = copy.copy(msg)  # header, angles, times, limits, intensities: as they came
        out.ranges = self.planned[g].process(np.asarray(msg.ranges, np.float32)).tolist()
        return out


def main():
    rospy.init_node("hallucinate")
    model = hallucinate.load(rospy.get_param("~weights", default_weights()))
    fusion = "raw" if rospy.get_param("~mode", "fused") == "raw" else "conservative"
    hallucinated = HallucinatedScans(model, fusion=fusion, overlap=rospy.get_param("~overlap", -1))
    publisher = rospy.Publisher("scan_hallucinated", LaserScan, queue_size=10)

    def on_scan(msg):
        try:
            publisher.publish(hallucinated(msg))
        except ValueError as e:
            rospy.logerr_throttle(5.0, f"hallucinate: cannot process this laser's scans: {e}")

    rospy.Subscriber("scan", LaserScan, on_scan, queue_size=10)
    rospy.loginfo(f"hallucinate: {model.spec}, fusion {fusion}, weights {model.path}")
    rospy.spin()


if __name__ == "__main__":
    main()
