// The distributional heads (head.hpp) on the authors' shape, skip add, gamma 2: LaplaceSpec and
// MixtureSpec. One translation unit, as for the Table I families.
#include "model_impl.hpp"

namespace hallucinate::cli {

std::unique_ptr<Model> make_distribution(HeadKind head, int components) {
  const ModelShape shape{126, Skip::add, 2, 1, head, components};
  if (head == HeadKind::laplace && components == 1) return std::make_unique<ModelImpl<LaplaceSpec>>(shape);
  if (head == HeadKind::laplace_mixture && components == MixtureSpec::head::components)
    return std::make_unique<ModelImpl<MixtureSpec>>(shape);
  return nullptr;
}

}  // namespace hallucinate::cli
