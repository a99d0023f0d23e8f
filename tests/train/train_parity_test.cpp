// The C++ trainer against PyTorch (goldens from python/make_train_goldens.py): the loss and every
// parameter gradient on one batch, the running statistics after it, and the whole state_dict after
// 10 Adam steps, for skip {none, add} x gamma {1/2, 2}, on 1 and 2 threads, with the BatchNorms
// normalising by the batch (train mode) and by their running statistics (frozen: fine-tuning). Gradients are checked in
// float64 and float32; Adam trajectories in float64 only: after 10 steps PyTorch's own float32 run is
// up to 1e-2 away from its float64 run (Adam turns rounding noise in the BatchNorm-cancelled conv
// biases into learning-rate-sized steps), so float32 trajectories cannot agree to 1e-4 with anything.
#include "parity.hpp"

namespace {
using namespace hallucinate;
using parity::check_adam;
using parity::check_gradients;

template <Skip skip, class Gamma>
void all_checks(const std::string& config) {
  using F64 = AuthorsSpec<skip, Gamma, double>;
  using F32 = AuthorsSpec<skip, Gamma, float>;
  for (int threads : {1, 2}) {
    check_gradients<F64>("train", config + "_f64", threads);
    check_gradients<F32>("train", config + "_f32", threads);
    check_adam<F64>("train", config + "_f64", threads);
    // Fine-tuning with every BatchNorm normalising by its running statistics (--frozen-statistics).
    check_gradients<F64>("train", config + "_f64_frozen", threads, {}, true);
    check_gradients<F32>("train", config + "_f32_frozen", threads, {}, true);
    check_adam<F64>("train", config + "_f64_frozen", threads, {}, true);
  }
}
}  // namespace

TEST_CASE("gradients and Adam steps match PyTorch: no skip, gamma 1/2") {
  all_checks<Skip::none, std::ratio<1, 2>>("authors_none_g1_2");
}
TEST_CASE("gradients and Adam steps match PyTorch: no skip, gamma 2") {
  all_checks<Skip::none, std::ratio<2>>("authors_none_g2");
}
TEST_CASE("gradients and Adam steps match PyTorch: skip add, gamma 1/2") {
  all_checks<Skip::add, std::ratio<1, 2>>("authors_add_g1_2");
}
TEST_CASE("gradients and Adam steps match PyTorch: skip add, gamma 2") {
  all_checks<Skip::add, std::ratio<2>>("authors_add_g2");
}
