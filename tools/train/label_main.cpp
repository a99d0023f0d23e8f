// hallucinate-label: training pairs for fine-tuning from a robot's recording (docs/finetune.md).
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <hallucinate/train/dataset.hpp>

#include "cli_common.hpp"
#include "hallucinate_sim/npy_writer.hpp"
#include "hallucinate_sim/output_files.hpp"
#include "labels.hpp"

namespace {
using namespace hallucinate;
using cli::Failure;

const char* usage =
    "usage: hallucinate-label RECORDING --out DIR [--val-fraction 0.1] [--stride 8] [--min-labelled 16]\n"
    "         [--beams 126] [--eps 0.05] [--robot-height 1.5] [--labels camera|truth]\n"
    "         [--accumulate SECONDS] [--map-range 8] [--min-points 3] [--laser-map METRES]\n"
    "         [--min-return-frames 2]\n"
    "RECORDING is a folder as docs/finetune.md describes (recording.txt, scans.npy, depth.npy). Each scan\n"
    "is labelled as the paper labels it: y = min(laser, depth camera projected to the scan) on the beams\n"
    "inside the camera's field of view; every other beam is unlabelled (label mask 0: it teaches nothing).\n"
    "The scans are cut into windows of BEAMS beams every STRIDE beams; a window with fewer than\n"
    "MIN-LABELLED labelled beams is dropped. The last VAL-FRACTION of the drive (by time) validates.\n"
    "Writes DIR/{train,val}_{x,y,mask}.npy for hallucinate-train --data DIR, and DIR/labels.txt.\n"
    "--accumulate S: what the camera saw within S seconds before or after (poses.npy places every frame\n"
    "in one map) labels instead: a beam's label is also at most its nearest obstacle point seen then\n"
    "(within MAP-RANGE metres), and a beam, in today's view or not, is labelled exactly when the camera\n"
    "saw its whole way out to its label (or MAP-RANGE). Static furniture is labelled from afar and from\n"
    "behind; keep S short where people walk.\n"
    "A 2.5 cm map cell with fewer than MIN-POINTS depth points over the drive is taken for depth noise.\n"
    "--laser-map METRES (default MAP-RANGE; 0: off, with --accumulate): the laser's own returns within\n"
    "METRES go into the map too. A cell the laser returned from in MIN-RETURN-FRAMES frames (default 2)\n"
    "within S seconds, more than 0.3 m before a beam's own return, bounds that beam's label: the beam\n"
    "went through it (glass, which the depth camera sees through) or was lost on it; a beam with no return\n"
    "went past every cell. A cell it returned from in fewer frames, that far before the return and the\n"
    "label, leaves the beam unlabelled. The scan's own returns are left out.\n"
    "--labels truth (simulated recordings only): every beam from truth.npy, for a reference run.\n";

struct Array {
  std::vector<float> values;
  std::size_t rows = 0, cols = 0;
};
Array read(const std::string& path, std::size_t rows, std::size_t cols) {
  train::NpyArray a;
  const Status s = train::read_npy(path, a);
  if (!s) throw Failure(s.message());
  if (a.rows != rows || a.cols != cols)
    throw Failure(path + " is " + std::to_string(a.rows) + " x " + std::to_string(a.cols) + "; recording.txt says " +
                  std::to_string(rows) + " x " + std::to_string(cols));
  return {std::vector<float>(a.values.begin(), a.values.end()), a.rows, a.cols};
}

int run(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(usage, stdout);
    return 0;
  }
  if (argc < 2 || argv[1][0] == '-') throw Failure("give the recording folder first (see --help)", 2);
  const std::string dir = argv[1];
  cli::Args a(argc - 1, argv + 1,
              {"--out", "--val-fraction", "--stride", "--min-labelled", "--beams", "--eps", "--robot-height", "--labels",
               "--accumulate", "--map-range", "--min-points", "--laser-map", "--min-return-frames"}, {});
  const std::string out = a.get("--out");
  if (out.empty()) throw Failure("--out DIR is required", 2);
  labels::Options o;
  o.window = static_cast<int>(a.integer("--beams", 126, 8, 4096));
  o.stride = static_cast<int>(a.integer("--stride", 8, 1, 4096));
  o.min_labelled = static_cast<int>(a.integer("--min-labelled", 16, 1, 4096));
  o.band.eps = a.number("--eps", 0.05);
  o.band.robot_height = a.number("--robot-height", 1.5);
  if (!(o.band.eps >= 0 && o.band.eps < o.band.robot_height)) throw Failure("need 0 <= --eps < --robot-height", 2);
  const double val_fraction = a.number("--val-fraction", 0.1);
  if (!(val_fraction >= 0 && val_fraction < 1)) throw Failure("--val-fraction must lie in [0, 1)", 2);
  const std::string source = a.get("--labels", "camera");
  if (source != "camera" && source != "truth") throw Failure("--labels must be camera or truth, not '" + source + "'", 2);
  o.from_truth = source == "truth";
  const double accumulate = a.number("--accumulate", 0.0), map_range = a.number("--map-range", 8.0);
  if (!(accumulate >= 0)) throw Failure("--accumulate must be >= 0 seconds", 2);
  if (!(map_range > 0.3)) throw Failure("--map-range must exceed the robot radius (0.3 m)", 2);
  const bool map_options = a.has("--laser-map") || a.has("--min-return-frames") || a.has("--min-points");
  if ((accumulate > 0 || map_options) && o.from_truth)
    throw Failure("--accumulate and the map's options label from the camera; not with --labels truth", 2);
  if (map_options && accumulate <= 0)
    throw Failure("--laser-map, --min-return-frames and --min-points belong to the drive's map: give --accumulate too", 2);
  const auto min_points = static_cast<std::uint32_t>(a.integer("--min-points", 3, 1, 1000000));
  const auto min_return_frames = static_cast<std::uint32_t>(a.integer("--min-return-frames", 2, 1, 1000000));
  const double laser_map = accumulate > 0 ? a.number("--laser-map", map_range) : 0.0;
  if (!(laser_map >= 0)) throw Failure("--laser-map must be >= 0 metres", 2);
  if (laser_map == 0 && a.has("--min-return-frames")) throw Failure("--min-return-frames needs the laser map (--laser-map > 0)", 2);

  std::ifstream info_file(dir + "/recording.txt");
  if (!info_file) throw Failure("cannot open '" + dir + "/recording.txt'");
  sim::RecordingInfo r;
  try {
    r = sim::parse_recording(info_file, dir + "/recording.txt");
  } catch (const std::runtime_error& e) {
    throw Failure(e.what());
  }
  // The model's grid is the S300's 0.5 degree; a laser with another spacing needs the front end's
  // resampling first (not done here yet).
  if (std::fabs(r.laser_angle_increment - pi / 360.0) > 1e-6)
    throw Failure(dir + "/recording.txt: laser_angle_increment " + std::to_string(r.laser_angle_increment) +
                  " rad; the model's beams are 0.5 degree (0.0087266 rad) apart");
  const Array scans = read(dir + "/scans.npy", r.frames, r.laser_beams);
  Array depth, truth;
  // A simulated recording's exact truth: labelled from (--labels truth), or the camera's labels are
  // measured against it (labels.txt's label_quality line).
  const bool has_truth = cli::file_exists(dir + "/truth.npy");
  if (o.from_truth && !has_truth) throw Failure("--labels truth: no '" + dir + "/truth.npy' (only a simulated recording has one)");
  if (has_truth) truth = read(dir + "/truth.npy", r.frames, r.laser_beams);
  if (!o.from_truth) depth = read(dir + "/depth.npy", r.frames, r.depth_width * r.depth_height);
  const std::vector<char> view = labels::camera_view(r);
  Array poses;
  labels::DriveMap map;
  // At most the whole drive (a longer window sees no more, and keeps frame + window in range).
  const auto window = static_cast<std::uint32_t>(std::min<double>(std::round(accumulate * r.rate), static_cast<double>(r.frames)));
  auto pose_of = [&](std::size_t f) {
    const float* p = poses.values.data() + 3 * f;
    return labels::DriveMap::Pose{p[0], p[1], p[2]};
  };
  map.min_points = min_points;
  if (accumulate > 0) {
    poses = read(dir + "/poses.npy", r.frames, 3);
    for (std::size_t i = 0; i < poses.values.size(); ++i)
      if (!std::isfinite(poses.values[i]) || std::fabs(poses.values[i]) > 1e6)
        throw Failure(dir + "/poses.npy: frame " + std::to_string(i / 3) + " has a pose value " + std::to_string(poses.values[i]) +
                      " (need finite metres and radians)");
    for (std::size_t f = 0; f < r.frames; ++f) {
      map.add(static_cast<std::uint32_t>(f), {depth.values.data() + f * depth.cols, r.depth_width, r.depth_height, 0}, r.camera,
              pose_of(f), o.band);
      if (laser_map > 0)
        map.add_scan(static_cast<std::uint32_t>(f), pose_of(f), r.laser_angle_min, r.laser_angle_increment,
                     scans.values.data() + f * r.laser_beams, r.laser_beams, laser_map);
    }
  }
  std::vector<float> near(r.laser_beams), returned(r.laser_beams), stray(r.laser_beams);
  const auto val_first = static_cast<std::size_t>(std::ceil(static_cast<double>(r.frames) * (1.0 - val_fraction)));
  labels::Pairs train_pairs, val_pairs;
  std::vector<float> camera, y(r.laser_beams), mask(r.laser_beams);
  std::size_t labelled = 0;
  // Against the truth, on labelled beams: hidden obstacles (the laser reads > 0.2 m beyond the truth)
  // and the labels that catch them (within 0.2 m); labels more than 0.2 m nearer than the truth.
  std::size_t hidden = 0, caught = 0, too_near = 0, within = 0, unlabelled_hidden = 0;
  for (std::size_t f = 0; f < r.frames; ++f) {
    const float* laser = scans.values.data() + f * r.laser_beams;
    labels::label_scan(r, laser, o.from_truth ? nullptr : depth.values.data() + f * depth.cols,
                       o.from_truth ? truth.values.data() + f * r.laser_beams : nullptr, o, view, camera, y.data(), mask.data());
    if (accumulate > 0) {
      const auto frame = static_cast<std::uint32_t>(f);
      map.nearest(frame, window, pose_of(f), r.laser_angle_min, r.laser_angle_increment, r.laser_beams, map_range, near.data());
      map.nearest_return(frame, window, min_return_frames, pose_of(f), r.laser_angle_min, r.laser_angle_increment,
                         r.laser_beams, laser_map, returned.data(), stray.data());
      for (std::size_t i = 0; i < r.laser_beams; ++i) {
        // The camera's map, then the laser's: a surface it returned from elsewhere in the drive, which
        // this beam went through (glass) or was lost on.
        const float label = labels::label_with_returns(
            groundtruth::fuse_beam(mask[i] != 0.f ? y[i] : laser[i], std::isfinite(near[i]) ? near[i] : NAN), laser[i], returned[i]);
        const double bearing = r.laser_angle_min + static_cast<double>(i) * r.laser_angle_increment;
        const double reach = std::isfinite(label) ? std::min<double>(label, map_range) : map_range;
        // From the robot's edge (0.3 m: its own footprint holds no obstacle) to just before the label.
        const bool verified = map.seen_along(frame, window, pose_of(f), bearing, 0.3, reach - 0.05);
        if (verified && !labels::doubted_by_returns(label, laser[i], stray[i])) {
          mask[i] = 1.f;
          y[i] = label;
        } else {
          mask[i] = 0.f;
          y[i] = NAN;
        }
      }
    }
    for (std::size_t i = 0; i < r.laser_beams; ++i) {
      const double cap = r.range_max;
      auto metres = [cap](float v) { return std::isfinite(v) ? std::min(double(v), cap) : cap; };
      const bool measured = has_truth && !o.from_truth;
      const double t = measured ? metres(truth.values[f * r.laser_beams + i]) : 0.0, x = metres(laser[i]);
      if (measured && mask[i] == 0.f) unlabelled_hidden += x - t > 0.2;
      if (mask[i] == 0.f) continue;
      ++labelled;
      if (!measured) continue;
      const double l = metres(y[i]);
      if (x - t > 0.2) {
        ++hidden;
        caught += l - t <= 0.2;
      }
      too_near += t - l > 0.2;
      within += std::fabs(l - t) <= 0.05;
    }
    labels::add_windows(laser, y.data(), mask.data(), static_cast<int>(r.laser_beams), o, f < val_first ? train_pairs : val_pairs);
  }
  if (train_pairs.count == 0) throw Failure("no window with " + std::to_string(o.min_labelled) + " labelled beams: nothing to train on");
  sim::OutputFiles files(out);
  auto write = [&](const std::string& name, const labels::Pairs& p) {
    if (p.count == 0) return;
    for (const auto& [suffix, data] : {std::pair<const char*, const std::vector<float>*>{"_x.npy", &p.x}, {"_y.npy", &p.y}, {"_mask.npy", &p.mask}}) {
      auto f = files.open(name + suffix);
      sim::write_npy(f, "<f4", *data, p.count, static_cast<std::size_t>(p.beams));
      sim::OutputFiles::close(f, name + suffix);
    }
  };
  write("train", train_pairs);
  write("val", val_pairs);
  auto fraction = [](const labels::Pairs& p) {
    std::size_t n = 0;
    for (float m : p.mask) n += m != 0.f;
    return p.mask.empty() ? 0.0 : 100.0 * static_cast<double>(n) / static_cast<double>(p.mask.size());
  };
  char line[512];
  std::snprintf(line, sizeof line,
                "recording %s\nframes %zu (%.1f min at %g Hz)\nlabels %s\nbeams_labelled %.1f %%\n"
                "train %zu windows (%.1f %% of their beams labelled)\nval %zu windows (%.1f %%)\n",
                dir.c_str(), r.frames, static_cast<double>(r.frames) / r.rate / 60.0, r.rate, source.c_str(),
                100.0 * static_cast<double>(labelled) / static_cast<double>(r.frames * r.laser_beams), train_pairs.count,
                fraction(train_pairs), val_pairs.count, fraction(val_pairs));
  std::string text = line;
  if (has_truth && !o.from_truth) {
    std::snprintf(line, sizeof line,
                  "label_quality against truth.npy: %.1f %% of labelled beams within 0.05 m; hidden obstacles caught %.1f %% "
                  "(%zu beams); labels > 0.2 m too near %.2f %%; of the drive's %zu hidden obstacle beams %zu caught, %zu labelled wrong, "
                  "%zu unlabelled\n",
                  100.0 * double(within) / double(std::max<std::size_t>(1, labelled)),
                  100.0 * double(caught) / double(std::max<std::size_t>(1, hidden)), hidden,
                  100.0 * double(too_near) / double(std::max<std::size_t>(1, labelled)), hidden + unlabelled_hidden, caught,
                  hidden - caught, unlabelled_hidden);
    text += line;
  }
  {
    auto f = files.open("labels.txt");
    f << text;
    sim::OutputFiles::close(f, "labels.txt");
  }
  files.commit();
  std::fputs(text.c_str(), stdout);
  return 0;
}
}  // namespace

int main(int argc, char** argv) { return cli::guarded("hallucinate-label", [&] { return run(argc, argv); }); }
