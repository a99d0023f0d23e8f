// Everything of the embedded core: the network type, its loader, and Eigen scan support.
#pragma once

#include "eigen.hpp"
#include "io/load.hpp"
#include "network.hpp"
#include "ring.hpp"
#include "split.hpp"
#include "spec.hpp"
#include "status.hpp"
