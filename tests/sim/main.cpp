// Test runner for the simulator and the depth-camera ground-truth pipeline.
#define DOCTEST_CONFIG_IMPLEMENT_WITH_MAIN
#include <doctest/doctest.h>
