// The authors' paddings with the paper's N: the decoder gives back 128 beams, not 126 -> error.
#include <hallucinate/network.hpp>
using namespace hallucinate;
using Bad = Spec<126, DefaultChannels, EncoderPaddings<3, 2, 2, 2>, DecoderPaddings<2, 2, 2, 2>, OutputPaddings<1, 1, 1, 1>, 5, 2,
                 Skip::none, std::ratio<2>, float>;
Network<Bad> net;
