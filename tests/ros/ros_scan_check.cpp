// ROS integration check for hallucinate_node: publishes the FLASER scans of a real CARMEN log as
// sensor_msgs/LaserScan on `scan`, receives `scan_hallucinated`, and checks every reply: one per scan,
// the same header and geometry, as many ranges, and (fused mode) never farther than the laser on a
// valid beam. Exit 0 when all hold, 1 otherwise, 2 for a setup problem (no master, no node, no log).
//   ros_scan_check LOG [--scans N] [--timeout SECONDS]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>

#include <hallucinate/formats/carmen.hpp>

namespace {

int failures = 0;
void fail(const std::string& what) {
  if (++failures <= 20) std::fprintf(stderr, "ros_scan_check: %s\n", what.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "hallucinate_check", ros::init_options::AnonymousName);
  if (argc < 2) {
    std::fprintf(stderr, "usage: ros_scan_check LOG [--scans N] [--timeout SECONDS]\n");
    return 2;
  }
  const std::string log_path = argv[1];
  int wanted = 60;
  double timeout = 30;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--scans") == 0) wanted = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--timeout") == 0) timeout = std::atof(argv[i + 1]);
  }
  std::ifstream file(log_path, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const hallucinate::formats::CarmenLog* known = hallucinate::formats::find_carmen_log(log_path);
  if (text.empty() || known == nullptr) {
    std::fprintf(stderr, "ros_scan_check: '%s' is not one of the known real logs\n", log_path.c_str());
    return 2;
  }

  // The log's scans as the messages a driver would publish.
  std::map<double, sensor_msgs::LaserScan> sent;  // by stamp: the reply carries the same header
  hallucinate::formats::CarmenReader<361> reader(text);
  while (static_cast<int>(sent.size()) < wanted && reader.next()) {
    const auto& r = reader.scan();
    hallucinate::scan::ScanGeometry g;
    if (!hallucinate::formats::flaser_geometry(r.count, known->range_max, g)) return 2;
    sensor_msgs::LaserScan m;
    m.header.frame_id = "laser";
    m.header.stamp = ros::Time(1.0 + 0.04 * static_cast<double>(sent.size()));  // distinct, increasing
    m.angle_min = g.angle_min;
    m.angle_max = g.angle_max;
    m.angle_increment = g.angle_increment;
    m.time_increment = 0.0001f;
    m.scan_time = 0.04f;
    m.range_min = 0.02f;
    m.range_max = g.range_max;
    m.ranges.assign(r.ranges.begin(), r.ranges.begin() + r.count);
    m.intensities.assign(static_cast<std::size_t>(r.count), 1.0f);
    sent[m.header.stamp.toSec()] = m;
  }
  if (!reader.status() || sent.empty()) {
    std::fprintf(stderr, "ros_scan_check: %s: %s\n", log_path.c_str(), reader.status().message());
    return 2;
  }

  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(timeout);
  while (!ros::master::check()) {
    if (ros::WallTime::now() > deadline) {
      std::fprintf(stderr, "ros_scan_check: no ROS master at %s\n", ros::master::getURI().c_str());
      return 2;
    }
    ros::WallDuration(0.1).sleep();
  }
  ros::NodeHandle nh;
  int received = 0;
  ros::Publisher pub = nh.advertise<sensor_msgs::LaserScan>("scan", 100);
  ros::Subscriber sub = nh.subscribe<sensor_msgs::LaserScan>("scan_hallucinated", 100,
      [&](const sensor_msgs::LaserScan::ConstPtr& out) {
        ++received;
        const auto it = sent.find(out->header.stamp.toSec());
        if (it == sent.end()) return fail("a reply with a stamp no scan had");
        const sensor_msgs::LaserScan& in = it->second;
        if (out->header.frame_id != in.header.frame_id) fail("frame_id changed");
        if (out->angle_min != in.angle_min || out->angle_max != in.angle_max ||
            out->angle_increment != in.angle_increment || out->range_min != in.range_min ||
            out->range_max != in.range_max || out->scan_time != in.scan_time || out->time_increment != in.time_increment)
          fail("geometry changed");
        if (out->ranges.size() != in.ranges.size()) return fail("the reply has another number of ranges");
        if (out->intensities != in.intensities) fail("intensities changed");
        for (std::size_t k = 0; k < in.ranges.size(); ++k) {
          const float r = in.ranges[k];
          const bool valid = std::isfinite(r) && r >= in.range_min && r < in.range_max;
          if (valid && !(out->ranges[k] <= r))
            fail("beam " + std::to_string(k) + ": fused " + std::to_string(out->ranges[k]) + " m > laser " +
                 std::to_string(r) + " m");
        }
        sent.erase(it);  // each scan answered once
      });

  // Both connections up before the first scan, so none is lost to discovery.
  while (pub.getNumSubscribers() == 0 || sub.getNumPublishers() == 0) {
    if (ros::WallTime::now() > deadline) {
      std::fprintf(stderr, "ros_scan_check: hallucinate_node did not connect (is it running?)\n");
      return 2;
    }
    ros::spinOnce();
    ros::WallDuration(0.05).sleep();
  }
  const std::size_t total = sent.size();
  std::vector<sensor_msgs::LaserScan> queue;
  for (const auto& kv : sent) queue.push_back(kv.second);
  ros::WallRate rate(25.0);  // the S300's scan rate
  for (const auto& m : queue) {
    pub.publish(m);
    ros::spinOnce();
    rate.sleep();
  }
  while (!sent.empty() && ros::WallTime::now() < deadline) {
    ros::spinOnce();
    ros::WallDuration(0.01).sleep();
  }
  if (!sent.empty()) fail(std::to_string(sent.size()) + " of " + std::to_string(total) + " scans got no reply");
  std::printf("ros_scan_check: %s: %zu scans of %zu beams sent, %d replies, %d problems\n", log_path.c_str(), total,
              queue.front().ranges.size(), received, failures);
  return failures == 0 ? 0 : 1;
}
