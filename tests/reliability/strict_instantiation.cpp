// Compiled only by scripts/stages/10-werror.sh (not a test): instantiates the core's templates on
// several specs and scalar types, so that strict warnings see the code a user's build would.
#include <hallucinate/hallucinate.hpp>
#include <hallucinate/parallel.hpp>

#include <memory>
#include <ratio>

using namespace hallucinate;

template <class S>
void use_network() {
  using Net = Network<S>;
  using T = typename S::scalar;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<typename Net::Workspace>();
  typename Net::Scan a{}, b{};
  Eigen::Matrix<T, S::beams, 1> e = Eigen::Matrix<T, S::beams, 1>::Zero(), f;
  net->infer(a, b, *ws);
  net->hallucinate(a, b, *ws);
  net->infer(e, f, *ws);
  net->hallucinate(e, f, *ws);
  net->infer(a.data(), b.data(), *ws);
  net->hallucinate(a.data(), b.data(), *ws);
  unsigned char bytes[16] = {};
  (void)io::load_safetensors(bytes, sizeof bytes, *net);
  (void)io::load_safetensors_file("/nonexistent", *net);
}

// The ring, one inference over two cores, and weights copied between window and ring.
template <class S>
void use_ring() {
  using Net = Network<S>;
  auto net = std::make_unique<Net>();
  auto window = std::make_unique<Network<typename S::base>>();
  copy_weights(*window, *net);
  auto ws = std::make_unique<typename Net::Workspace>();
  typename Net::Scan a{}, b{};
  net->infer(a, b, *ws);
  SecondCore cores;
  auto split = std::make_unique<SplitWorkspace<S, 2>>();
  cores.infer(*net, a.data(), b.data(), *split);
  cores.hallucinate(*net, a.data(), b.data(), *split);
}

// A distributional head's belief and what is derived from it.
template <class S>
void use_head() {
  use_network<S>();
  using Net = Network<S>;
  using T = typename S::scalar;
  auto net = std::make_unique<Net>();
  auto ws = std::make_unique<typename Net::Workspace>();
  auto belief = std::make_unique<typename Net::Belief>();
  typename Net::Scan a{}, b{};
  net->infer_belief(a.data(), *belief, *ws);
  net->hallucinate_belief(a.data(), *belief, *ws);
  net->hallucinate_at_risk(a.data(), T(0.05), b.data(), *ws);
  quantile(*belief, T(0.1), b.data());
  probability_within(*belief, T(0.5), b.data());
  spread(*belief, b.data());
}

int main() {
  use_network<DefaultSpec>();
  use_head<LaplaceSpec>();
  use_head<MixtureSpec>();
  use_head<PaperSpec<Skip::none, LaplaceMixtureHead<3, std::ratio<1, 2>>, double>>();
  use_ring<Ring<MixtureSpec, 720>>();
  use_ring<DefaultRingSpec>();
  use_ring<Ring<AuthorsSpec<Skip::none, std::ratio<1, 2>, double>, 720>>();
  use_network<PaperSpec<>>();
  use_network<AuthorsSpec<Skip::none, std::ratio<1>>>();
  use_network<AuthorsSpec<Skip::add, std::ratio<1, 2>, double>>();
  use_network<PaperSpec<Skip::none, std::ratio<3, 4>, double>>();
  io::SafetensorsView view;
  unsigned char bytes[16] = {};
  (void)view.open(bytes, sizeof bytes);
  char value[32];
  std::size_t length = 0;
  (void)view.metadata("max_range", value, sizeof value, length);
  return 0;
}
