// The distributional heads (head.hpp) on the authors' shape, skip add, gamma 2: LaplaceSpec and
// MixtureSpec, and the mixture one level deeper (DeepMixtureSpec). One translation unit, as for the
// Table I families.
#include "model_impl.hpp"

namespace hallucinate::cli {

template std::unique_ptr<Model> make_family_model<SpecFamily::heads>(const ModelShape&);

}  // namespace hallucinate::cli
