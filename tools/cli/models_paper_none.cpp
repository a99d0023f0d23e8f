// PaperSpec<Skip::none, gamma> for the Table I gammas (N = 128): one translation unit per family.
#include "model_impl.hpp"

namespace hallucinate::cli {

template std::unique_ptr<Model> make_family_model<SpecFamily::paper_none>(const ModelShape&);

}  // namespace hallucinate::cli
