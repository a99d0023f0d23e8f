// The distributional heads (head.hpp) on the authors' shape, skip add, gamma 2: LaplaceSpec and
// MixtureSpec, and the mixture one level deeper (DeepMixtureSpec). One translation unit, as for the
// Table I families.
#include "model_impl.hpp"

namespace hallucinate::cli {

std::unique_ptr<Model> make_distribution(HeadKind head, int components, int depth) {
  const ModelShape shape{126, Skip::add, 2, 1, head, components, depth};
  if (head == HeadKind::laplace && components == 1 && depth == LaplaceSpec::depth)
    return std::make_unique<ModelImpl<LaplaceSpec>>(shape);
  if (head == HeadKind::laplace_mixture && components == MixtureSpec::head::components && depth == MixtureSpec::depth)
    return std::make_unique<ModelImpl<MixtureSpec>>(shape);
  if (head == HeadKind::laplace_mixture && components == DeepMixtureSpec::head::components &&
      depth == DeepMixtureSpec::depth)
    return std::make_unique<ModelImpl<DeepMixtureSpec>>(shape);
  return nullptr;
}

}  // namespace hallucinate::cli
