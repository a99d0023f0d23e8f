# The installed package, as a user's project meets it: install into a scratch prefix, then configure,
# build and run tests/consumer with find_package(hallucinate).
add_test(NAME installed_package_consumer
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${CMAKE_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
          -DGOLDEN=${HALLUCINATE_GOLDEN_DIR}/authors_add_g2.safetensors
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
