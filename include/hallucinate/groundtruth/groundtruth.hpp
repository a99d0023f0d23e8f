// Ground truth for "Hallucinating Robots" from a robot's own depth camera and laser:
// project the depth image to one closest distance per laser beam and take min(laser, camera).
#pragma once

#include "hallucinate/groundtruth/depth_projection.hpp"
#include "hallucinate/status.hpp"
