// One unit that runs Network<DefaultSpec>::infer and nothing else: neon_fma.cmake disassembles it to
// see the kernel's instructions (aarch64 builds only, tests/arm/tests.cmake).
#include <hallucinate/network.hpp>

using Net = hallucinate::Network<hallucinate::DefaultSpec>;

void neon_fma_probe_infer(const Net& net, const float* scaled_in, float* scaled_out, Net::Workspace& ws) noexcept {
  net.infer(scaled_in, scaled_out, ws);
}
