// AuthorsSpec<Skip::none, gamma> for the Table I gammas (N = 126): one translation unit per family.
#include "model_impl.hpp"

namespace hallucinate::cli {

template <class Gamma>
using authors_none_spec = Table1Spec<126, Skip::none, Gamma>;

std::unique_ptr<Model> make_authors_none(int gamma_num, int gamma_den) {
  return make_family<authors_none_spec>(ModelShape{126, Skip::none, gamma_num, gamma_den});
}

}  // namespace hallucinate::cli
