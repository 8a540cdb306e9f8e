# The Python package (python/) from the build tree, with Debian's interpreter
# (GEOMLOSS_TORCH_PYTHON): PYTHONPATH=BUILD/python and the built programs for the fixtures.
# Each script exits 77 (skipped) when it cannot import torch.
foreach(name losses data runs)
  add_test(NAME python_${name} COMMAND ${GEOMLOSS_TORCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(python_${name} PROPERTIES SKIP_RETURN_CODE 77 LABELS python TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;GEOMLOSS_BIN_DIR=$<TARGET_FILE_DIR:geomloss>")
endforeach()
