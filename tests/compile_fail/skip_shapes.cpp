// N=130 with padding 3 everywhere: encoder lengths 66, 34, 18, 10 but the decoder's 22 != 18 -> error.
#include <hallucinate/network.hpp>
using namespace hallucinate;
using Bad = Spec<130, DefaultChannels, EncoderPaddings<3, 3, 3, 3>, DecoderPaddings<1, 1, 1, 1>, OutputPaddings<1, 1, 1, 1>, 5, 2,
                 Skip::add, std::ratio<2>, float>;
Network<Bad> net;
