// Must not compile: a Hallucinator declared for one core (the default CoreCount) run on a SecondCore.
#include <hallucinate/hallucinate.hpp>
#include <hallucinate/parallel.hpp>
#include <hallucinate/scan/scan.hpp>

void run(const hallucinate::Network<hallucinate::DefaultSpec>& net, const float* in, float* out) {
  using H = hallucinate::scan::Hallucinator<hallucinate::DefaultSpec, 1024, 1>;
  static H h(net);
  static H::Workspace ws;
  hallucinate::SecondCore cores;
  h.process(in, out, ws, cores);
}
