// Everything of the embedded core: the spec, the network, its split and its loader; no threads
// (parallel.hpp) and no Eigen needed. Eigen scans come with it when Eigen is on the include path.
#pragma once

#if defined(__has_include)
#if __has_include(<Eigen/Core>)
#include "eigen.hpp"
#endif
#endif
#include "io/load.hpp"
#include "network.hpp"
#include "ring.hpp"
#include "split.hpp"
#include "spec.hpp"
#include "status.hpp"
