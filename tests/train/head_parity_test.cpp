// The losses beyond RMSLE against PyTorch (goldens from python/make_head_train_goldens.py), with the
// checks and tolerances of train_parity_test (parity.hpp): the Laplace and the 2-component mixture
// heads by negative log-likelihood (nll, and truncated_nll: the belief conditioned on [0, 1]), the point
// head by the pinball loss at two levels, a label mask on three of them, and the masked mixture with
// frozen BatchNorm statistics (fine-tuning).
#include "parity.hpp"

namespace {
using namespace hallucinate;
using parity::check_adam;
using parity::check_gradients;

template <class Head, Skip skip = Skip::add>
void all_checks(const std::string& config, train::Loss loss, bool frozen_statistics = false) {
  using F64 = AuthorsSpec<skip, Head, double>;
  using F32 = AuthorsSpec<skip, Head, float>;
  for (int threads : {1, 2}) {
    check_gradients<F64>("train_heads", config + "_f64", threads, loss, frozen_statistics);
    check_gradients<F32>("train_heads", config + "_f32", threads, loss, frozen_statistics);
    check_adam<F64>("train_heads", config + "_f64", threads, loss, frozen_statistics);
  }
}
train::Loss nll() { return {train::LossKind::nll, 0.5}; }
train::Loss pinball(double q) { return {train::LossKind::pinball, q}; }
}  // namespace

TEST_CASE("Laplace head, NLL: gradients and Adam steps match PyTorch") {
  all_checks<LaplaceHead<std::ratio<2>>>("laplace_add_g2", nll());
}
TEST_CASE("mixture of 2 Laplace, NLL: gradients and Adam steps match PyTorch") {
  all_checks<LaplaceMixtureHead<2, std::ratio<2>>>("mixture2_add_g2", nll());
}
TEST_CASE("Laplace head, truncated NLL: gradients and Adam steps match PyTorch") {
  all_checks<LaplaceHead<std::ratio<2>>>("truncated_laplace_add_g2", {train::LossKind::truncated_nll, 0.5});
}
TEST_CASE("mixture of 2 Laplace, truncated NLL: gradients and Adam steps match PyTorch") {
  all_checks<LaplaceMixtureHead<2, std::ratio<2>>>("truncated_mixture2_add_g2", {train::LossKind::truncated_nll, 0.5});
}
TEST_CASE("point head, pinball at 0.2: gradients and Adam steps match PyTorch") {
  all_checks<std::ratio<2>>("pinball_add_g2_q0.2", pinball(0.2));
}
TEST_CASE("point head without skips, gamma 1/2, pinball at 0.9: gradients and Adam steps match PyTorch") {
  all_checks<std::ratio<1, 2>, Skip::none>("pinball_none_g1_2_q0.9", pinball(0.9));
}
// A label mask (NaN targets: beams a depth camera never saw) leaves them out of the loss, which is the
// mean over the labelled beams; every gradient and Adam step as PyTorch's masked mean gives them.
TEST_CASE("label mask, point head, RMSLE: gradients and Adam steps match PyTorch's masked mean") {
  all_checks<std::ratio<2>>("masked_rmsle_add_g2", {train::LossKind::rmsle, 0.5});
}
TEST_CASE("label mask, mixture of 2 Laplace, NLL: gradients and Adam steps match PyTorch's masked mean") {
  all_checks<LaplaceMixtureHead<2, std::ratio<2>>>("masked_mixture2_add_g2", nll());
}
TEST_CASE("label mask, point head, pinball at 0.2: gradients and Adam steps match PyTorch's masked mean") {
  all_checks<std::ratio<2>>("masked_pinball_add_g2_q0.2", pinball(0.2));
}
// Fine-tuning as finetune.sh runs it: masked labels, NLL, the BatchNorms by their running statistics.
TEST_CASE("label mask, mixture of 2 Laplace, NLL, frozen statistics: gradients and Adam steps match PyTorch") {
  all_checks<LaplaceMixtureHead<2, std::ratio<2>>>("frozen_masked_mixture2_add_g2", nll(), true);
}
TEST_CASE("the automatic loss is the head's own; a loss the head cannot use is refused") {
  CHECK(train::resolve_loss<PointHead<>>({}).kind == train::LossKind::rmsle);
  CHECK(train::resolve_loss<LaplaceHead<>>({}).kind == train::LossKind::nll);
  CHECK_THROWS_AS(train::resolve_loss<PointHead<>>(nll()), std::invalid_argument);
  CHECK_THROWS_AS(train::resolve_loss<PointHead<>>({train::LossKind::truncated_nll, 0.5}), std::invalid_argument);
  CHECK(train::resolve_loss<LaplaceMixtureHead<2>>({train::LossKind::truncated_nll, 0.5}).kind == train::LossKind::truncated_nll);
  CHECK_THROWS_AS(train::resolve_loss<LaplaceHead<>>(pinball(0.5)), std::invalid_argument);
  CHECK_THROWS_AS(train::resolve_loss<LaplaceMixtureHead<2>>({train::LossKind::rmsle, 0.5}), std::invalid_argument);
  CHECK_THROWS_AS(train::resolve_loss<PointHead<>>(pinball(1.0)), std::invalid_argument);
  CHECK_THROWS_AS(train::resolve_loss<PointHead<>>(pinball(0.0)), std::invalid_argument);
}
