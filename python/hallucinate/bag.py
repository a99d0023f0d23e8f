"""python3 -m hallucinate.bag IN.bag OUT.bag --topic /scan: a ROS 1 bag's copy with the hallucinated scans.

Every message of IN.bag is copied to OUT.bag byte for byte, with its topic, time and connection
header. Each sensor_msgs/LaserScan on --topic gets a twin on --out-topic (default: the topic with
"_hallucinated", as hallucinate_node names its output) at the same bag time, with the same header,
angles, times, limits and intensities; only its ranges change. The options are the node's: REP 117
sanitising with the message's range_min / range_max, --mode fused (min(laser, hallucinated)) or raw,
--overlap. Errors are one line and exit status 1; OUT.bag is then not written (nor replaced).
Needs Debian's python3-rosbag.
"""
import argparse
import os
import sys
import tempfile
from typing import Any, Optional

import numpy as np

from . import Hallucinator, Model, load
from .weights import default_weights

__all__ = ["hallucinate_bag", "main"]


class BagError(Exception):
    """A bag this command cannot turn into an output bag; the message is one line."""


def _geometry(msg):
    return (msg.angle_min, msg.angle_max, msg.angle_increment, msg.range_min, msg.range_max, len(msg.ranges))


def hallucinate_bag(in_path: str, out_path: str, topic: str, model: Model, out_topic: Optional[str] = None,
                    **options: Any) -> int:
    """Writes OUT as IN plus the hallucinated twin of every LaserScan on `topic`; returns the number of
    scans hallucinated. `options` go to Hallucinator (fusion, overlap, sanitising, no_return_at, ...).
    Raises BagError (one line) and leaves `out_path` as it was on any failure."""
    try:
        import rosbag
    except ImportError as e:
        raise BagError(f"python3-rosbag is not installed ({e})") from None
    if os.path.abspath(in_path) == os.path.abspath(out_path):
        raise BagError(f"{out_path}: the output would overwrite the input")
    try:
        src = rosbag.Bag(in_path)
    except (OSError, rosbag.ROSBagException) as e:
        raise BagError(f"{in_path}: cannot read the bag: {e}") from None
    with src:
        topics = src.get_type_and_topic_info().topics
        if topic not in topics and "/" + topic in topics:  # `scan` for `/scan`, as a node would resolve it
            topic = "/" + topic
        out_topic = out_topic or topic + "_hallucinated"
        if topic not in topics:
            raise BagError(f"{in_path}: no topic {topic} (topics: {', '.join(sorted(topics)) or 'none'})")
        if topics[topic].msg_type != "sensor_msgs/LaserScan":
            raise BagError(f"{in_path}: {topic} carries {topics[topic].msg_type}, not sensor_msgs/LaserScan")
        if out_topic in topics:
            raise BagError(f"{in_path}: already has a topic {out_topic}: give another --out-topic")
        directory = os.path.dirname(os.path.abspath(out_path))
        fd, tmp = tempfile.mkstemp(prefix=".hallucinate-", suffix=".bag", dir=directory)
        os.close(fd)
        count = 0
        try:
            hallucinators = {}
            with rosbag.Bag(tmp, "w") as dst:
                for name, raw, t, header in src.read_messages(raw=True, return_connection_header=True):
                    dst.write(name, raw, t, raw=True, connection_header=header)
                    if name != topic:
                        continue
                    msg = raw[4]()
                    msg.deserialize(raw[1])
                    g = _geometry(msg)
                    h = hallucinators.get(g)
                    if h is None:  # planned once per laser geometry, as the node does
                        try:
                            h = Hallucinator.from_scan(model, msg, **options)
                        except ValueError as e:
                            raise BagError(f"{in_path}: {topic} at {t.to_sec():.6f} s: {e}") from None
                        hallucinators[g] = h
                    msg.ranges = h.process(np.asarray(msg.ranges, dtype=np.float32)).tolist()
                    dst.write(out_topic, msg, t)
                    count += 1
            os.replace(tmp, out_path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return count


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m hallucinate.bag", description=__doc__.split("\n\n")[0])
    p.add_argument("input", metavar="IN.bag")
    p.add_argument("output", metavar="OUT.bag")
    p.add_argument("--topic", default="/scan", help="the LaserScan topic (default /scan)")
    p.add_argument("--out-topic", help="the hallucinated scans' topic (default: TOPIC_hallucinated)")
    p.add_argument("--weights", help="a .safetensors file (default: as the CLI: $HALLUCINATE_WEIGHTS, the "
                                     "installed model, the source tree's)")
    p.add_argument("--mode", choices=("fused", "raw"), default="fused")
    p.add_argument("--overlap", type=int, default=-1, help="beams neighbouring windows share (-1: half a window)")
    p.add_argument("--sanitising", choices=("rep117", "authors_training"), default="rep117")
    p.add_argument("--no-return-at", type=float, action="append", default=[], metavar="M",
                   help="a driver's no-return code [m] (repeatable)")
    p.add_argument("--beams", type=int)
    p.add_argument("--skip", choices=("add", "none"))
    p.add_argument("--gamma")
    p.add_argument("--verbose", action="store_true")
    a = p.parse_args(argv)
    weights = a.weights or default_weights()
    try:
        model = load(weights, beams=a.beams, skip=a.skip, gamma=a.gamma)
        count = hallucinate_bag(a.input, a.output, a.topic, model, out_topic=a.out_topic,
                                fusion="raw" if a.mode == "raw" else "conservative", overlap=a.overlap,
                                sanitising=a.sanitising, no_return_at=a.no_return_at)
    except (OSError, ValueError, BagError) as e:
        print(f"hallucinate.bag: {e}", file=sys.stderr)
        return 1
    if a.verbose:
        print(f"hallucinate.bag: {count} scans of {a.topic} hallucinated ({model.spec}, {a.mode})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
