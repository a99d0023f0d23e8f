// PaperSpec<Skip::add, gamma> for the Table I gammas (N = 128): one translation unit per family.
#include "model_impl.hpp"

namespace hallucinate::cli {

template <class Gamma>
using paper_add_spec = Table1Spec<128, Skip::add, Gamma>;

std::unique_ptr<Model> make_paper_add(int gamma_num, int gamma_den) {
  return make_family<paper_add_spec>(ModelShape{128, Skip::add, gamma_num, gamma_den});
}

}  // namespace hallucinate::cli
