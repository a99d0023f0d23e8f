// The encoder's and the decoder's paddings swapped: a compile error, not a different network.
#include <hallucinate/network.hpp>
using namespace hallucinate;
using Swapped = Spec<126, DefaultChannels, DecoderPaddings<2, 2, 2, 3>, EncoderPaddings<3, 2, 2, 2>,
                     OutputPaddings<1, 1, 1, 1>, 5, 2, Skip::add, std::ratio<2>, float>;
Network<Swapped> net;
