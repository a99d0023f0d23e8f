// hallucinate-train: trains the autoencoder on .npy pairs with the paper's recipe, on this CPU.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <hallucinate/train/init.hpp>
#include <hallucinate/train/trainer.hpp>

#include "cli_common.hpp"

namespace {
using namespace hallucinate;
using cli::Failure;

const char* usage =
    "usage: hallucinate-train (--data DIR | --train-x F --train-y F [--val-x F --val-y F]) --out FILE\n"
    "         [--epochs 2000] [--batch 32] [--lr 0.001] [--skip add|none] [--gamma 2|1/2|1|4]\n"
    "         [--noise 0.02 (metres, 0 = none)] [--no-flip] [--seed 0] [--threads 2] [--patience 0]\n"
    "         [--checkpoint FILE (default OUT.ckpt)] [--resume] [--init WEIGHTS] [--max-range 30] [--quiet]\n"
    "         [--head point|laplace|mixture2|mixture2_deep|mixture2_wide] [--loss rmsle|nll|truncated_nll|pinball]\n"
    "         [--quantile Q] [--train-mask F] [--val-mask F] [--time-limit MINUTES]\n"
    "         [--lr-schedule constant|cosine] [--lr-final 0] [--lr-hold 0] [--frozen-statistics]\n"
    "--data DIR reads DIR/train_{x,y}.npy and, if present, DIR/val_{x,y}.npy (x: laser in metres, NaN/inf\n"
    "allowed; y: ground truth in metres) and DIR/{train,val}_mask.npy. A label mask (same shape, 1 = the\n"
    "beam has ground truth, 0 = it has none, e.g. a depth camera never saw it) keeps unlabelled beams out\n"
    "of the loss and the validation figures. With validation data OUT holds the best epoch by validation\n"
    "RMSLE; --patience P stops after P epochs without improvement. --resume continues from the checkpoint.\n"
    "--head laplace|mixture2: a per-beam belief (skip add, gamma 2), trained by nll (the default there: the\n"
    "mixture's likelihood on the whole line) or truncated_nll (the deployed belief's: the mixture\n"
    "conditioned on [0, max range]). The point head trains by rmsle (default) or by pinball at level Q\n"
    "(its output: a range the truth is nearer than with probability Q). Then the best epoch is the best\n"
    "validation loss of the same kind. --init from a point model starts a laplace/mixture2 model from\n"
    "it. mixture2_deep: the mixture on DeepMixtureSpec (five levels, channels 16,32,64,128,256), trained\n"
    "from scratch; mixture2_wide: the same at twice the channels (32,...,512). With --init and no --head, the head is the\n"
    "file's (fine-tuning), and OUT keeps the file's default_risk, default_far and risk_calibration (a starting point:\n"
    "fit them again with tools/train/fit_risk_calibration.py and choose_risk.py). --time-limit M: stop before an epoch that would end after M minutes (each is\n"
    "expected to take as long as the last): a robot's training budget. --lr-schedule cosine: each epoch's\n"
    "rate falls from --lr towards --lr-final over --epochs (PyTorch's CosineAnnealingLR, T_max = epochs);\n"
    "--lr-hold H lays that cosine over the last --epochs - H epochs instead: the first H + 1 run at --lr.\n"
    "--frozen-statistics (fine-tuning): every BatchNorm normalises by the --init file's running statistics\n"
    "and keeps them (PyTorch: each BatchNorm1d in eval mode while the model trains).\n";

struct Settings {
  std::string train_x, train_y, val_x, val_y, train_mask, val_mask, out, checkpoint, init, data, skip, gamma, head;
  int epochs = 2000, patience = 0;
  double time_limit_s = INFINITY;
  bool resume = false, quiet = false;
  double max_range = 30.0;
  train::TrainOptions options;
};

std::string fmt(double v, const char* f = "%.6f") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string quantile_text(const Settings& st) { return fmt(st.options.loss.quantile, "%.17g"); }
// The checkpoint's best validation figure (of the trained loss).
std::string best_key(const Settings& st) { return std::string("best_val_") + train::loss_name(st.options.loss.kind); }

train::Dataset<float> load(const std::string& x, const std::string& y, const std::string& mask, double max_range) {
  train::Dataset<float> d;
  Status s = train::load_dataset(x, y, max_range, d);
  if (s && !mask.empty()) s = train::apply_label_mask(mask, d);
  if (!s) throw Failure(s.message());
  return d;
}

std::string meta_or(const io::SafetensorsView& f, const char* key, const std::string& fallback) {
  char buf[2048];  // longer than any value the loader takes (io/metadata.hpp), a risk_calibration too
  std::size_t n = 0;
  return f.metadata(key, buf, sizeof buf, n) ? std::string(buf, n) : fallback;
}

// The head a weights file states, in --head's words (point, laplace, mixture2, mixture2_deep, mixture2_wide).
std::string head_of(const io::SafetensorsView& f) {
  return cli::head_option_of(meta_or(f, "head", ""), meta_or(f, "components", ""), meta_or(f, "channels", ""));
}

struct FileBytes {
  std::vector<unsigned char> bytes;
  io::SafetensorsView view;
};
std::unique_ptr<FileBytes> open_safetensors(const std::string& path) {
  auto f = std::make_unique<FileBytes>();
  std::FILE* fp = std::fopen(path.c_str(), "rb");
  if (!fp) throw Failure("cannot open '" + path + "'");
  unsigned char buf[65536];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, fp)) > 0) f->bytes.insert(f->bytes.end(), buf, buf + n);
  std::fclose(fp);
  Status s = f->view.open(f->bytes.data(), f->bytes.size());
  if (s) s = io::verify_checksum(f->view);  // a damaged --init or checkpoint file is refused
  if (!s) throw Failure(path + ": " + s.message());
  return f;
}

// --init: a file of this run's model (the same head), or, for a distributional head, a point model of
// the same shape and gamma (train/init.hpp). What the file's metadata states must match the run.
template <class S>
void init_from_file(const Settings& st, train::Parameters<S>& p) {
  auto f = open_safetensors(st.init);
  const std::string head = head_of(f->view);
  auto check = [&](const char* key, const std::string& want) {
    const std::string have = meta_or(f->view, key, want);
    if (have != want) throw Failure(st.init + ": --init file has " + key + " " + have + ", this run " + want);
  };
  check("beams", std::to_string(S::beams));
  check("skip", st.skip);
  double g = 0, want = 0;
  if (io::detail::parse_ratio(meta_or(f->view, "gamma", st.gamma), g) && io::detail::parse_ratio(st.gamma, want) && g != want)
    throw Failure(st.init + ": --init file has gamma " + meta_or(f->view, "gamma", "") + ", this run " + st.gamma);
  // The last layer's channels: 1 for a point model (convs.<last>.weight is [in, out, k]).
  io::TensorInfo last;
  const std::string key = std::string(torch_conv_name) + "." + std::to_string(S::layers - 1) + ".weight";
  if (!f->view.find(key, last) || last.rank != 3) throw Failure(st.init + ": tensor '" + key + "' is missing or not 3-d");
  const auto channels = static_cast<long long>(last.shape[1]);
  if constexpr (is_distribution_head<typename S::head>) {
    if (channels == 1 && head == "point") {
      if (st.options.frozen_statistics)
        throw Failure(st.init + ": --frozen-statistics keeps the --init file's BatchNorm statistics, and a point model "
                      "has none for a " + st.head + " head's new channels");
      train::Parameters<train::point_spec_t<S>> point;
      const Status s = train::read_state_dict(f->view, point);
      if (!s) throw Failure(st.init + ": " + s.message());
      train::init_from_point(point, p);
      return;
    }
  }
  if (channels != S::head_channels || head != st.head)
    throw Failure(st.init + ": --init file is a " + head + " model (" + std::to_string(channels) + " output channels); a " +
                  st.head + " model starts from a " + st.head + (st.head == "point" ? "" : " or a point") + " model");
  const Status s = train::read_state_dict(f->view, p);
  if (!s) throw Failure(st.init + ": " + s.message());
}

// A fine-tuned copy keeps its base's risk levels: the default_risk (and default_far) its card chose and the risk
// calibration (asked level -> the belief's own). Without them it would run at the belief's median
// instead of the level the base was chosen at, and a comparison with the base would mostly measure
// that. Fine-tuning moves the belief, so they are where to start, not a fit: the file says whence
// they came, and fit_risk_calibration.py / choose_risk.py fit them again. A --resume takes them
// from the checkpoint, which carries this run's metadata.
const char* const risk_level_keys[] = {"default_risk", "default_far", "default_risk_chosen_on", "default_far_chosen_on",
                                       "risk_calibration", "risk_calibration_fitted_on", "risk_levels_from"};

void inherit_risk_levels(const Settings& st, train::Metadata& meta) {
  const std::string& from = st.resume ? st.checkpoint : st.init;
  if (from.empty()) return;
  auto f = open_safetensors(from);
  if (!st.resume && head_of(f->view) != st.head)
    return;  // a point model has no risk levels to give
  for (const char* key : risk_level_keys) {
    const std::string v = meta_or(f->view, key, "");
    if (!v.empty()) meta[key] = v;
  }
  if (!st.resume && (meta.count("default_risk") || meta.count("default_far") || meta.count("risk_calibration"))) {
    if (!meta.count("risk_levels_from")) meta["risk_levels_from"] = st.init;
    if (!st.quiet)
      std::printf("kept %s's risk levels (default_risk %s, default_far %s, %s): fit them again on this data with "
                  "tools/train/fit_risk_calibration.py and choose_risk.py\n",
                  st.init.c_str(), meta.count("default_risk") ? meta["default_risk"].c_str() : "none",
                  meta.count("default_far") ? meta["default_far"].c_str() : "none",
                  meta.count("risk_calibration") ? "a risk calibration" : "no risk calibration");
  }
}

template <class S>
int train_with(const Settings& st, const train::Dataset<float>& data, const train::Dataset<float>* val) {
  train::Parameters<S> p;
  train::init_like_pytorch(p, st.options.seed);
  int first_epoch = 1, best_epoch = 0, stale = 0;
  double best = INFINITY;
  if (!st.init.empty()) init_from_file<S>(st, p);  // fine-tuning: start from a weights file (Adam starts fresh)
  train::Trainer<S> trainer(p, st.options);
  if (st.resume) {
    auto f = open_safetensors(st.checkpoint);
    Status s = train::read_state_dict(f->view, p);
    if (!s) throw Failure(st.checkpoint + ": " + s.message());
    auto& adam = trainer.adam();
    if (!(s = train::read_tensor(f->view, "adam.exp_avg", adam.m.size(), adam.m.data())) ||
        !(s = train::read_tensor(f->view, "adam.exp_avg_sq", adam.v.size(), adam.v.data())))
      throw Failure(st.checkpoint + ": " + s.message());
    adam.steps = std::stoll(meta_or(f->view, "adam_steps", "0"));
    first_epoch = std::stoi(meta_or(f->view, "epoch", "0")) + 1;
    if (meta_or(f->view, "loss", "rmsle") != train::loss_name(st.options.loss.kind) ||
        meta_or(f->view, "quantile", "") != (st.options.loss.kind == train::LossKind::pinball ? quantile_text(st) : ""))
      throw Failure("checkpoint '" + st.checkpoint + "' was made with --loss " + meta_or(f->view, "loss", "rmsle") + " " +
                    meta_or(f->view, "quantile", ""));
    best = std::stod(meta_or(f->view, best_key(st).c_str(), "inf"));
    best_epoch = std::stoi(meta_or(f->view, "best_epoch", "0"));
    stale = std::stoi(meta_or(f->view, "stale_epochs", "0"));
    const std::string schedule = meta_or(f->view, "lr_schedule", "constant");
    if (schedule != train::schedule_name(st.options.lr.schedule))
      throw Failure("checkpoint '" + st.checkpoint + "' was made with --lr-schedule " + schedule);
    if (st.options.lr.schedule == train::LrSchedule::cosine &&
        (meta_or(f->view, "lr_epochs", "") != std::to_string(st.options.lr.epochs) ||
         meta_or(f->view, "lr_final", "") != fmt(st.options.lr.final_rate, "%g") ||
         meta_or(f->view, "lr_hold", "0") != std::to_string(st.options.lr.hold) ||
         meta_or(f->view, "lr", "") != fmt(st.options.lr.initial, "%g")))
      throw Failure("checkpoint '" + st.checkpoint + "' lays its cosine schedule from --lr " +
                    meta_or(f->view, "lr", "?") + " to --lr-final " + meta_or(f->view, "lr_final", "?") +
                    " over --epochs " + meta_or(f->view, "lr_epochs", "?") + " after --lr-hold " +
                    meta_or(f->view, "lr_hold", "0") + "; resume with the same");
    if ((meta_or(f->view, "batchnorm", "") == "frozen statistics") != st.options.frozen_statistics)
      throw Failure("checkpoint '" + st.checkpoint + "' was made " + (st.options.frozen_statistics ? "without" : "with") +
                    " --frozen-statistics; resume with the same");
    if (meta_or(f->view, "seed", "") != std::to_string(st.options.seed))
      throw Failure("checkpoint '" + st.checkpoint + "' was made with --seed " + meta_or(f->view, "seed", "?"));
    if (!st.quiet) std::printf("resuming after epoch %d (best %.6f at epoch %d)\n", first_epoch - 1, best, best_epoch);
  }
  trainer.parameters_changed();

  train::Metadata meta = train::spec_metadata<S>(st.max_range);
  meta["trainer"] = "hallucinate-train";
  meta["dataset"] = st.data.empty() ? st.train_x : st.data;
  meta["seed"] = std::to_string(st.options.seed);
  meta["noise_m"] = fmt(st.options.augmentation.noise_metres, "%g");
  meta["flip"] = st.options.augmentation.flip ? "0.5" : "0";
  meta["batch"] = std::to_string(st.options.batch);
  meta["lr"] = fmt(st.options.lr.initial, "%g");
  if (st.options.lr.schedule != train::LrSchedule::constant) {
    meta["lr_schedule"] = train::schedule_name(st.options.lr.schedule);
    meta["lr_final"] = fmt(st.options.lr.final_rate, "%g");
    meta["lr_epochs"] = std::to_string(st.options.lr.epochs);
    if (st.options.lr.hold > 0) meta["lr_hold"] = std::to_string(st.options.lr.hold);
  }
  meta["threads"] = std::to_string(st.options.threads);
  if (!st.init.empty()) meta["init"] = st.init;
  if constexpr (is_distribution_head<typename S::head>) inherit_risk_levels(st, meta);
  if (!st.train_mask.empty()) meta["label_mask"] = st.train_mask;
  if (st.options.frozen_statistics) meta["batchnorm"] = "frozen statistics";
  if (st.options.loss.kind != train::LossKind::rmsle) meta["loss"] = train::loss_name(st.options.loss.kind);
  if (st.options.loss.kind == train::LossKind::pinball) meta["quantile"] = quantile_text(st);
  const bool by_rmsle = st.options.loss.kind == train::LossKind::rmsle;

  auto write_out = [&](int epoch, const train::Score& val) {
    train::Metadata m = meta;
    m["epochs"] = std::to_string(epoch);
    if (val.rmsle == val.rmsle) m["val_rmsle"] = fmt(val.rmsle);
    if (!by_rmsle && val.loss == val.loss) m[std::string("val_") + train::loss_name(st.options.loss.kind)] = fmt(val.loss);
    const Status s = train::write_file_atomic(st.out, train::state_dict_bytes(p, m));
    if (!s) throw Failure(s.message());
  };

  int epoch = first_epoch;
  const auto started = std::chrono::steady_clock::now();
  double last_epoch_s = 0.0;
  for (; epoch <= st.epochs; ++epoch) {
    // The next epoch is expected to take as long as the last: start it only if it ends in time.
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count() + last_epoch_s > st.time_limit_s) {
      if (!st.quiet) std::printf("time limit: another epoch would end after %g min; stopping before epoch %d\n", st.time_limit_s / 60.0, epoch);
      break;
    }
    const auto t0 = std::chrono::steady_clock::now();
    const double loss = trainer.epoch(data, epoch);
    const double train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!std::isfinite(loss)) throw Failure("training diverged at epoch " + std::to_string(epoch) + " (loss " + fmt(loss) + ")");
    train::Score score{NAN, NAN, 0};
    bool improved = false;
    if (val) {
      score = trainer.validate(*val, st.max_range);
      const double v = score.loss;  // the RMSLE for an rmsle run
      improved = v < best;
      if (improved) {
        best = v;
        best_epoch = epoch;
        stale = 0;
        write_out(epoch, score);
      } else {
        ++stale;
      }
    } else {
      write_out(epoch, score);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    last_epoch_s = seconds;
    if (!st.quiet) {
      std::printf("epoch %d/%d loss %.6f", epoch, st.epochs, loss);
      if (st.options.lr.schedule != train::LrSchedule::constant) std::printf(" lr %.6g", st.options.lr.at(epoch));
      if (!by_rmsle && trainer.epoch_rmsle() == trainer.epoch_rmsle()) std::printf(" rmsle %.6f", trainer.epoch_rmsle());
      if (val && by_rmsle) std::printf(" val_rmsle %.6f%s", score.rmsle, improved ? " *" : "");
      if (val && !by_rmsle)
        std::printf(" val_%s %.6f val_rmsle %.6f%s", train::loss_name(st.options.loss.kind), score.loss, score.rmsle,
                    improved ? " *" : "");
      std::printf(" time %.2fs (train %.2fs)\n", seconds, train_seconds);
      std::fflush(stdout);
    }
    train::Metadata cm = meta;
    cm["epoch"] = std::to_string(epoch);
    cm[best_key(st)] = fmt(best, "%.17g");
    cm["best_epoch"] = std::to_string(best_epoch);
    cm["stale_epochs"] = std::to_string(stale);
    const Status s = train::write_checkpoint(st.checkpoint, p, trainer.adam(), cm);
    if (!s) throw Failure(s.message());
    if (val && st.patience > 0 && stale >= st.patience) {
      if (!st.quiet) std::printf("early stop: no validation improvement for %d epochs\n", st.patience);
      ++epoch;
      break;
    }
  }
  if (!st.quiet) {
    if (val)
      std::printf("done: best val_%s %.6f at epoch %d; wrote %s\n", train::loss_name(st.options.loss.kind), best, best_epoch,
                  st.out.c_str());
    else std::printf("done: %d epochs; wrote %s\n", epoch - 1, st.out.c_str());
  }
  return 0;
}

int run(int argc, char** argv) {
  if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
    std::fputs(usage, stdout);
    return 0;
  }
  cli::Args a(argc, argv,
              {"--data", "--train-x", "--train-y", "--val-x", "--val-y", "--out", "--epochs", "--batch", "--lr",
               "--lr-schedule", "--lr-final", "--lr-hold", "--skip", "--gamma", "--noise", "--seed", "--threads", "--patience",
               "--checkpoint", "--init", "--max-range", "--head", "--loss", "--quantile", "--train-mask", "--val-mask",
               "--time-limit"},
              {"--no-flip", "--resume", "--quiet", "--frozen-statistics"});
  Settings st;
  st.data = a.get("--data");
  if (!st.data.empty()) {
    if (a.has("--train-x") || a.has("--train-y")) throw Failure("give --data or --train-x/--train-y, not both", 2);
    st.train_x = st.data + "/train_x.npy";
    st.train_y = st.data + "/train_y.npy";
    if (cli::file_exists(st.data + "/val_x.npy")) {
      st.val_x = st.data + "/val_x.npy";
      st.val_y = st.data + "/val_y.npy";
    }
    if (cli::file_exists(st.data + "/train_mask.npy")) st.train_mask = st.data + "/train_mask.npy";
    if (!st.val_x.empty() && cli::file_exists(st.data + "/val_mask.npy")) st.val_mask = st.data + "/val_mask.npy";
  } else {
    st.train_x = a.get("--train-x");
    st.train_y = a.get("--train-y");
    if (st.train_x.empty() || st.train_y.empty()) throw Failure("no training data: give --data DIR or --train-x and --train-y", 2);
  }
  if (a.has("--val-x") != a.has("--val-y")) throw Failure("--val-x and --val-y go together", 2);
  if (a.has("--val-x")) {
    st.val_x = a.get("--val-x");
    st.val_y = a.get("--val-y");
  }
  if (a.has("--train-mask")) st.train_mask = a.get("--train-mask");
  if (a.has("--val-mask")) {
    if (st.val_x.empty()) throw Failure("--val-mask needs validation data (--val-x/--val-y or DIR/val_x.npy)", 2);
    st.val_mask = a.get("--val-mask");
  }
  st.out = a.get("--out");
  if (st.out.empty()) throw Failure("--out FILE is required", 2);
  st.checkpoint = a.get("--checkpoint", st.out + ".ckpt");
  st.init = a.get("--init");
  st.resume = a.has("--resume");
  if (st.resume && !st.init.empty()) throw Failure("--resume and --init exclude each other", 2);
  if (st.resume && !cli::file_exists(st.checkpoint)) throw Failure("--resume: no checkpoint '" + st.checkpoint + "'", 1);
  st.quiet = a.has("--quiet");
  st.epochs = static_cast<int>(a.integer("--epochs", 2000, 1, 1000000));
  st.patience = static_cast<int>(a.integer("--patience", 0, 0, 1000000));
  st.skip = a.get("--skip", "add");
  st.gamma = a.get("--gamma", "2");
  if (a.has("--time-limit")) {
    st.time_limit_s = 60.0 * a.number("--time-limit", 0.0);
    if (!(st.time_limit_s > 0)) throw Failure("--time-limit must be a positive number of minutes", 2);
  }
  std::string init_head = "point";
  if (!st.init.empty() && !a.has("--head")) {  // fine-tuning: the file's own head
    auto f = open_safetensors(st.init);
    init_head = head_of(f->view);
  }
  st.head = a.get("--head", init_head);
  if (!cli::is_head_option(st.head))
    throw Failure(std::string("--head must be ") + cli::head_options_text + ", not '" + st.head + "'", 2);
  const bool point = st.head == "point";
  const std::string loss = a.get("--loss", point ? "rmsle" : "nll");
  if (!train::loss_kind_of(loss, st.options.loss.kind))
    throw Failure("--loss must be " + train::named_losses_text() + ", not '" + loss + "'", 2);
  const bool likelihood = train::is_likelihood(st.options.loss.kind);
  if (likelihood && point) throw Failure("--loss " + loss + " needs a distributional head (--head laplace or mixture2)", 2);
  if (!likelihood && !point)
    throw Failure("--loss " + loss + " is for the point head; a " + st.head + " head trains by nll or truncated_nll", 2);
  if (loss == "pinball") {
    if (!a.has("--quantile")) throw Failure("--loss pinball needs --quantile Q (the level, in (0, 1))", 2);
    st.options.loss.quantile = a.number("--quantile", 0.5);
    if (!(st.options.loss.quantile > 0 && st.options.loss.quantile < 1))
      throw Failure("--quantile must lie strictly between 0 and 1, not " + a.get("--quantile"), 2);
  } else if (a.has("--quantile")) {
    throw Failure("--quantile is the pinball loss's level: give it with --loss pinball", 2);
  }
  st.max_range = a.number("--max-range", 30.0);
  if (!(st.max_range > 0)) throw Failure("--max-range must be positive", 2);
  st.options.batch = static_cast<int>(a.integer("--batch", 32, 1, 65536));
  st.options.threads = static_cast<int>(a.integer("--threads", 2, 1, 256));
  st.options.lr.initial = a.number("--lr", 1e-3);
  if (!(st.options.lr.initial > 0)) throw Failure("--lr must be a positive number", 2);
  const std::string schedule = a.get("--lr-schedule", "constant");
  if (schedule == "cosine") st.options.lr.schedule = train::LrSchedule::cosine;
  else if (schedule != "constant") throw Failure("--lr-schedule must be constant or cosine, not '" + schedule + "'", 2);
  if (a.has("--lr-final") && st.options.lr.schedule != train::LrSchedule::cosine)
    throw Failure("--lr-final is where the cosine schedule ends: give it with --lr-schedule cosine", 2);
  st.options.lr.final_rate = a.number("--lr-final", 0.0);
  if (!(st.options.lr.final_rate >= 0 && st.options.lr.final_rate <= st.options.lr.initial))
    throw Failure("--lr-final must lie in [0, --lr]", 2);
  st.options.lr.epochs = st.epochs;
  if (a.has("--lr-hold") && st.options.lr.schedule != train::LrSchedule::cosine)
    throw Failure("--lr-hold is how long the cosine schedule waits: give it with --lr-schedule cosine", 2);
  st.options.lr.hold = static_cast<int>(a.integer("--lr-hold", 0, 0, 1 << 30));
  if (st.options.lr.hold > 0 && st.options.lr.hold > st.epochs - 2)
    throw Failure("--lr-hold must be at most --epochs - 2: the cosine's first epoch runs at --lr too", 2);
  st.options.seed = static_cast<std::uint64_t>(a.integer("--seed", 0, 0, (1LL << 62)));
  st.options.augmentation.flip = !a.has("--no-flip");
  st.options.frozen_statistics = a.has("--frozen-statistics");
  if (st.options.frozen_statistics && st.init.empty() && !st.resume)
    throw Failure("--frozen-statistics keeps the BatchNorm statistics of an --init file; from scratch there are none", 2);
  st.options.augmentation.noise_metres = a.number("--noise", 0.02);
  st.options.augmentation.max_range = st.max_range;
  if (st.options.augmentation.noise_metres < 0) throw Failure("--noise must be >= 0 (metres)", 2);

  const auto data = load(st.train_x, st.train_y, st.train_mask, st.max_range);
  std::unique_ptr<train::Dataset<float>> val;
  if (!st.val_x.empty()) {
    val = std::make_unique<train::Dataset<float>>(load(st.val_x, st.val_y, st.val_mask, st.max_range));
    if (val->beams != data.beams)
      throw Failure("validation scans have " + std::to_string(val->beams) + " beams, training scans " +
                    std::to_string(data.beams));
  }
  if (!st.train_mask.empty() && train::labelled_beams(data) == 0) throw Failure(st.train_mask + ": no beam is labelled");
  if (!st.quiet && !st.train_mask.empty())
    std::printf("label mask: %.1f %% of the training beams labelled%s\n",
                100.0 * double(train::labelled_beams(data)) / double(data.y.size()),
                val && !st.val_mask.empty()
                    ? (", " + fmt(100.0 * double(train::labelled_beams(*val)) / double(val->y.size()), "%.1f") + " % of the validation beams").c_str()
                    : "");
  if (!st.quiet)
    std::printf("training on %d pairs x %d beams%s; %sskip %s, gamma %s, noise %g m, flip %s, batch %d, %d threads, seed %llu\n",
                data.count, data.beams, val ? (", validating on " + std::to_string(val->count)).c_str() : "",
                point && loss == "rmsle" ? "" : ("head " + st.head + ", loss " + loss + (loss == "pinball" ? " at " + fmt(st.options.loss.quantile, "%g") : "") + ", ").c_str(),
                st.skip.c_str(), st.gamma.c_str(), st.options.augmentation.noise_metres,
                st.options.augmentation.flip ? "yes" : "no", st.options.batch, st.options.threads,
                static_cast<unsigned long long>(st.options.seed));
  int rc = 0;
  cli::with_head_spec(data.beams, st.skip, st.gamma, st.head,
                      [&](auto spec) { rc = train_with<decltype(spec)>(st, data, val.get()); });
  return rc;
}
}  // namespace

int main(int argc, char** argv) { return cli::guarded("hallucinate-train", [&] { return run(argc, argv); }); }
