# Examples; each is also built by the test suite so that none rots.
