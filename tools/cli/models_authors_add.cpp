// AuthorsSpec<Skip::add, gamma> for the Table I gammas (N = 126): one translation unit per family.
#include "model_impl.hpp"

namespace hallucinate::cli {

template <class Gamma>
using authors_add_spec = Table1Spec<126, Skip::add, Gamma>;

std::unique_ptr<Model> make_authors_add(int gamma_num, int gamma_den) {
  return make_family<authors_add_spec>(ModelShape{126, Skip::add, gamma_num, gamma_den});
}

}  // namespace hallucinate::cli
