#include <hallucinate/hallucinate.hpp>
using namespace hallucinate;
Network<AuthorsSpec<>> a;
Network<PaperSpec<Skip::none, std::ratio<1, 2>, double>> b;
void f(Network<AuthorsSpec<>>::Workspace& ws) {
  std::array<float, 126> in{}, out{};
  a.infer(in, out, ws);
}
