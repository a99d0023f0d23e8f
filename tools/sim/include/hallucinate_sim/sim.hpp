// The whole simulator: scenes, object families, sensors, datasets, demo scenes.
#pragma once

#include "hallucinate_sim/camera.hpp"
#include "hallucinate_sim/dataset.hpp"
#include "hallucinate_sim/demo_files.hpp"
#include "hallucinate_sim/demos.hpp"
#include "hallucinate_sim/families.hpp"
#include "hallucinate_sim/laser.hpp"
#include "hallucinate_sim/populate.hpp"
#include "hallucinate_sim/recipe.hpp"
#include "hallucinate_sim/scan_pair.hpp"
#include "hallucinate_sim/scene.hpp"
#include "hallucinate_sim/scene_io.hpp"
#include "hallucinate_sim/svg.hpp"
