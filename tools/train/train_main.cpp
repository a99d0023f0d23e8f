// hallucinate-train: trains the autoencoder on .npy pairs with the paper's recipe, on this CPU.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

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
    "--data DIR reads DIR/train_{x,y}.npy and, if present, DIR/val_{x,y}.npy (x: laser in metres, NaN/inf\n"
    "allowed; y: ground truth in metres). With validation data OUT holds the best epoch by validation\n"
    "RMSLE; --patience P stops after P epochs without improvement. --resume continues from the checkpoint.\n";

struct Settings {
  std::string train_x, train_y, val_x, val_y, out, checkpoint, init, data, skip, gamma;
  int epochs = 2000, patience = 0;
  bool resume = false, quiet = false;
  double max_range = 30.0;
  train::TrainOptions options;
};

std::string fmt(double v, const char* f = "%.6f") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

train::Dataset<float> load(const std::string& x, const std::string& y, double max_range) {
  train::Dataset<float> d;
  const Status s = train::load_dataset(x, y, max_range, d);
  if (!s) throw Failure(s.message());
  return d;
}

std::string meta_or(const io::SafetensorsView& f, const char* key, const std::string& fallback) {
  char buf[256];
  std::size_t n = 0;
  return f.metadata(key, buf, sizeof buf, n) ? std::string(buf, n) : fallback;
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

template <class S>
int train_with(const Settings& st, const train::Dataset<float>& data, const train::Dataset<float>* val) {
  train::Parameters<S> p;
  train::init_like_pytorch(p, st.options.seed);
  int first_epoch = 1, best_epoch = 0, stale = 0;
  double best = INFINITY;
  if (!st.init.empty()) {  // fine-tuning: start from a weights file (Adam starts fresh)
    auto f = open_safetensors(st.init);
    const Status s = train::read_state_dict(f->view, p);
    if (!s) throw Failure(st.init + ": " + s.message());
  }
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
    best = std::stod(meta_or(f->view, "best_val_rmsle", "inf"));
    best_epoch = std::stoi(meta_or(f->view, "best_epoch", "0"));
    stale = std::stoi(meta_or(f->view, "stale_epochs", "0"));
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
  meta["lr"] = fmt(st.options.lr, "%g");
  meta["threads"] = std::to_string(st.options.threads);
  if (!st.init.empty()) meta["init"] = st.init;

  auto write_out = [&](int epoch, double val) {
    train::Metadata m = meta;
    m["epochs"] = std::to_string(epoch);
    if (val == val) m["val_rmsle"] = fmt(val);
    const Status s = train::write_file_atomic(st.out, train::state_dict_bytes(p, m));
    if (!s) throw Failure(s.message());
  };

  int epoch = first_epoch;
  for (; epoch <= st.epochs; ++epoch) {
    const auto t0 = std::chrono::steady_clock::now();
    const double loss = trainer.epoch(data, epoch);
    const double train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!std::isfinite(loss)) throw Failure("training diverged at epoch " + std::to_string(epoch) + " (loss " + fmt(loss) + ")");
    double v = NAN;
    bool improved = false;
    if (val) {
      v = trainer.validate(*val, st.max_range).rmsle;
      improved = v < best;
      if (improved) {
        best = v;
        best_epoch = epoch;
        stale = 0;
        write_out(epoch, v);
      } else {
        ++stale;
      }
    } else {
      write_out(epoch, NAN);
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!st.quiet) {
      std::printf("epoch %d/%d loss %.6f", epoch, st.epochs, loss);
      if (val) std::printf(" val_rmsle %.6f%s", v, improved ? " *" : "");
      std::printf(" time %.2fs (train %.2fs)\n", seconds, train_seconds);
      std::fflush(stdout);
    }
    train::Metadata cm = meta;
    cm["epoch"] = std::to_string(epoch);
    cm["best_val_rmsle"] = fmt(best, "%.17g");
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
    if (val) std::printf("done: best val_rmsle %.6f at epoch %d; wrote %s\n", best, best_epoch, st.out.c_str());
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
              {"--data", "--train-x", "--train-y", "--val-x", "--val-y", "--out", "--epochs", "--batch", "--lr", "--skip",
               "--gamma", "--noise", "--seed", "--threads", "--patience", "--checkpoint", "--init", "--max-range"},
              {"--no-flip", "--resume", "--quiet"});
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
  st.max_range = a.number("--max-range", 30.0);
  if (!(st.max_range > 0)) throw Failure("--max-range must be positive", 2);
  st.options.batch = static_cast<int>(a.integer("--batch", 32, 1, 65536));
  st.options.threads = static_cast<int>(a.integer("--threads", 2, 1, 256));
  st.options.lr = a.number("--lr", 1e-3);
  st.options.seed = static_cast<std::uint64_t>(a.integer("--seed", 0, 0, (1LL << 62)));
  st.options.augmentation.flip = !a.has("--no-flip");
  st.options.augmentation.noise_metres = a.number("--noise", 0.02);
  st.options.augmentation.max_range = st.max_range;
  if (st.options.augmentation.noise_metres < 0) throw Failure("--noise must be >= 0 (metres)", 2);

  const auto data = load(st.train_x, st.train_y, st.max_range);
  std::unique_ptr<train::Dataset<float>> val;
  if (!st.val_x.empty()) {
    val = std::make_unique<train::Dataset<float>>(load(st.val_x, st.val_y, st.max_range));
    if (val->beams != data.beams)
      throw Failure("validation scans have " + std::to_string(val->beams) + " beams, training scans " +
                    std::to_string(data.beams));
  }
  if (!st.quiet)
    std::printf("training on %d pairs x %d beams%s; skip %s, gamma %s, noise %g m, flip %s, batch %d, %d threads, seed %llu\n",
                data.count, data.beams, val ? (", validating on " + std::to_string(val->count)).c_str() : "",
                st.skip.c_str(), st.gamma.c_str(), st.options.augmentation.noise_metres,
                st.options.augmentation.flip ? "yes" : "no", st.options.batch, st.options.threads,
                static_cast<unsigned long long>(st.options.seed));
  int rc = 0;
  cli::with_spec(data.beams, st.skip, st.gamma, [&](auto spec) { rc = train_with<decltype(spec)>(st, data, val.get()); });
  return rc;
}
}  // namespace

int main(int argc, char** argv) { return cli::guarded("hallucinate-train", [&] { return run(argc, argv); }); }
