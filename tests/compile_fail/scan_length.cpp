// A 128-beam scan given to the 126-beam network -> error naming both lengths.
#include <hallucinate/network.hpp>
using namespace hallucinate;
void f(const Network<DefaultSpec>& net, Network<DefaultSpec>::Workspace& ws) {
  std::array<float, 128> in{}, out{};
  net.infer(in, out, ws);
}
