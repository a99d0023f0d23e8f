// Compiles every front-end and parser header under -Wconversion -Wshadow -Werror, in float and double.
#include <hallucinate/formats/carmen.hpp>
#include <hallucinate/formats/text.hpp>
#include <hallucinate/scan/scan.hpp>

namespace {
template <class S, class R>
[[maybe_unused]] void instantiate() {
  using H = hallucinate::scan::Hallucinator<S, 1024, 3>;
  static hallucinate::Network<S> net;
  static H h(net);
  static typename H::Workspace ws;
  static R in[541], out[541];
  const hallucinate::scan::Laser lasers[3] = {};
  (void)h.configure(lasers, 3, hallucinate::scan::Options{});
  (void)h.process(in, out, ws);
  hallucinate::formats::TextScanReader<128, R> text("1 2 3");
  (void)text.next();
  hallucinate::formats::CarmenReader<361> carmen("FLASER 1 1 0 0 0 0 0 0 0 h 0");
  (void)carmen.next();
}
}  // namespace

void hallucinate_scan_strict_instantiations();
void hallucinate_scan_strict_instantiations() {
  instantiate<hallucinate::DefaultSpec, float>();
  instantiate<hallucinate::PaperSpec<hallucinate::Skip::add, std::ratio<2>, double>, double>();
}
