#include <hallucinate/network.hpp>
using namespace hallucinate;
using Bad = Spec<128, DefaultChannels, EncoderPaddings<2, 2, 2>, DecoderPaddings<2, 2, 2, 2>, OutputPaddings<1, 1, 1, 1>, 5, 2,
                 Skip::add, std::ratio<2>, float>;
Network<Bad> net;
