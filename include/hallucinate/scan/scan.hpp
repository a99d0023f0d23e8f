// Everything between a laser scan and the network: views, sanitising, resampling, windows, fusion.
#pragma once

#include "fuse.hpp"
#include "grid.hpp"
#include "hallucinator.hpp"
#include "sanitise.hpp"
#include "view.hpp"
#include "windows.hpp"
