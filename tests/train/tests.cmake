# Training: parity with PyTorch (goldens made at build time by python/make_train_goldens.py; none
# is committed), data and CLI checks.
set(_hl_train_golden ${HALLUCINATE_GOLDEN_DIR}/train)
add_custom_command(
  OUTPUT ${_hl_train_golden}/stamp
  COMMAND ${HALLUCINATE_PYTHON} ${PROJECT_SOURCE_DIR}/python/make_train_goldens.py --out ${_hl_train_golden}
  COMMAND ${CMAKE_COMMAND} -E touch ${_hl_train_golden}/stamp
  DEPENDS ${PROJECT_SOURCE_DIR}/python/make_train_goldens.py ${PROJECT_SOURCE_DIR}/python/train.py ${_hl_ref_sources}
  COMMENT "PyTorch: writing training parity goldens")
add_custom_target(hallucinate_train_goldens ALL DEPENDS ${_hl_train_golden}/stamp)

hallucinate_test(train_parity_test train/train_parity_test.cpp)
add_dependencies(train_parity_test hallucinate_train_goldens)
set_tests_properties(train_parity_test PROPERTIES COST 1000)  # ctest -j: start the longest first
# The trainer's programs are built with -march=native (AVX-512 tiles here): the same parity there.
if(HALLUCINATE_HAS_MARCH_NATIVE)
  hallucinate_test(train_parity_test_native train/train_parity_test.cpp)
  add_dependencies(train_parity_test_native hallucinate_train_goldens)
  target_compile_options(train_parity_test_native PRIVATE -march=native)
endif()

# The losses beyond RMSLE (NLL of the Laplace and mixture heads, pinball on the point head): the same
# checks, goldens from python/make_head_train_goldens.py.
set(_hl_head_train_golden ${HALLUCINATE_GOLDEN_DIR}/train_heads)
add_custom_command(
  OUTPUT ${_hl_head_train_golden}/stamp
  COMMAND ${HALLUCINATE_PYTHON} ${PROJECT_SOURCE_DIR}/python/make_head_train_goldens.py --out ${_hl_head_train_golden}
  COMMAND ${CMAKE_COMMAND} -E touch ${_hl_head_train_golden}/stamp
  DEPENDS ${PROJECT_SOURCE_DIR}/python/make_head_train_goldens.py ${PROJECT_SOURCE_DIR}/python/make_train_goldens.py
          ${_hl_ref_sources}
  COMMENT "PyTorch: writing head training parity goldens")
add_custom_target(hallucinate_head_train_goldens ALL DEPENDS ${_hl_head_train_golden}/stamp)
hallucinate_test(train_head_parity_test train/head_parity_test.cpp)
add_dependencies(train_head_parity_test hallucinate_head_train_goldens)
set_tests_properties(train_head_parity_test PROPERTIES COST 900)
if(HALLUCINATE_HAS_MARCH_NATIVE)
  hallucinate_test(train_head_parity_test_native train/head_parity_test.cpp)
  add_dependencies(train_head_parity_test_native hallucinate_head_train_goldens)
  target_compile_options(train_head_parity_test_native PRIVATE -march=native)
endif()

hallucinate_test(train_data_test train/data_test.cpp)
add_dependencies(train_data_test hallucinate_train_goldens)
hallucinate_test(train_label_mask_test train/label_mask_test.cpp)
add_dependencies(train_label_mask_test hallucinate_train_goldens)  # its temporary files live in the golden folder

# The programs end to end (tiny synthetic dataset): PyTorch loads what hallucinate-train writes and
# agrees with hallucinate-eval; same seed, same bytes; resume equals an uninterrupted run; bad input
# fails with one line and leaves no file.
if(TARGET hallucinate-train AND TARGET hallucinate-eval)
  add_test(NAME train_cli_test
    COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/cli_check.py
            --train $<TARGET_FILE:hallucinate-train> --eval $<TARGET_FILE:hallucinate-eval>
            --work ${CMAKE_CURRENT_BINARY_DIR}/train_cli)
endif()

# The heads and losses on the command line: bad --head/--loss/--quantile and incompatible --init files
# refused with one line; --init from a point model; eval's NLL, calibration lines and CSV; the
# reliability diagram (tools/train/reliability.py).
if(TARGET hallucinate-train AND TARGET hallucinate-eval)
  add_test(NAME train_head_cli_test
    COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/head_cli_check.py
            --train $<TARGET_FILE:hallucinate-train> --eval $<TARGET_FILE:hallucinate-eval>
            --work ${CMAKE_CURRENT_BINARY_DIR}/train_head_cli $<$<TARGET_EXISTS:hallucinate_cli>:--cli=$<TARGET_FILE:hallucinate_cli>>)
endif()

# tools/train/fit_risk_calibration.py on made-up calibration curves whose knots are known.
add_test(NAME train_fit_risk_calibration_test
  COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/fit_risk_calibration_check.py)

# tools/train/recalibration_study.py on made-up calibration curves whose answers are known.
add_test(NAME train_recalibration_study_test
  COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/recalibration_study_check.py)

# tools/train/finetune_gap.py (the fine-tuning study's gap table) on made-up tables whose answers are known.
add_test(NAME train_finetune_gap_test
  COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/finetune_gap_check.py)

# Fine-tuning on a robot's own recording (docs/finetune.md), end to end on a tiny simulated drive:
# hallucinate-sim record, hallucinate-label's refusals, tools/train/finetune.sh.
if(TARGET hallucinate-train AND TARGET hallucinate-eval AND TARGET hallucinate-label AND TARGET hallucinate-sim)
  add_test(NAME train_finetune_test
    COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/finetune_check.py
            --build ${PROJECT_BINARY_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/train_finetune)
endif()

# The committed models (weights/default.safetensors, the shipped mixture; weights/point.safetensors):
# C++ loader, PyTorch loader, agreement.
hallucinate_test(train_weights_test train/weights_test.cpp)
target_compile_definitions(train_weights_test PRIVATE
  HALLUCINATE_SHIPPED_WEIGHTS_FILE="${PROJECT_SOURCE_DIR}/weights/default.safetensors"
  HALLUCINATE_POINT_WEIGHTS_FILE="${PROJECT_SOURCE_DIR}/weights/point.safetensors")
if(TARGET hallucinate-eval)
  foreach(_w default point)
    add_test(NAME train_weights_pytorch_test_${_w}
      COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/weights_check.py
              ${PROJECT_SOURCE_DIR}/weights/${_w}.safetensors $<TARGET_FILE:hallucinate-eval> ${CMAKE_CURRENT_BINARY_DIR}/train_weights_${_w})
  endforeach()
endif()

# The distributional heads trained in C++: NLL lowers the loss and calibrates; --init from a point
# model; the calibration count.
hallucinate_test(train_head_training_test train/head_training_test.cpp)
if(NOT HALLUCINATE_TEST_TRAINING_EFFECTS)
  # Its two 500-step NLL trainings took 288 s of the sanitizer stage (ASan, -O1); the rest still runs.
  set_tests_properties(train_head_training_test PROPERTIES DISABLED ON)
  add_test(NAME train_head_training_test_short
           COMMAND train_head_training_test "--test-case-exclude=NLL training*")
endif()

# tools/train/choose_risk.py (a model's default risk levels from validation scenes) on made-up tables.
add_test(NAME train_choose_risk_test
  COMMAND ${HALLUCINATE_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/train/choose_risk_check.py)
