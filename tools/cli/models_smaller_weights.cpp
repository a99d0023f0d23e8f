// The paper's configuration (DefaultSpec) and the shipped model (DeepMixtureSpec) with fp16 and int8
// weights (layers/weight_storage.hpp). One translation unit, as for the Table I families.
#include "model_impl.hpp"

namespace hallucinate::cli {

template std::unique_ptr<Model> make_family_model<SpecFamily::smaller_weights>(const ModelShape&);

}  // namespace hallucinate::cli
