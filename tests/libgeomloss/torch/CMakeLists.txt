# Tests of the LibTorch ops (libgeomloss/torch). Each gtest file is one LibTorch translation
# unit (about 20-30 s to compile), so the checks are grouped by concern:
#   ops_gradient_test     autograd gradients against central differences (float64)
#   ops_reference_test    values and gradients against the plain-tensor implementation
#   ops_edge_cases_test   sign invariance, empty images, input checks and their messages
foreach(unit ops_gradient ops_reference ops_edge_cases)
  geomloss_add_test(torch_${unit}_test SOURCES ${unit}_test.cpp LIBS geomloss::test_support_torch geomloss::torch
                    LABELS torch)
endforeach()

# Python: the same .so through torch.ops.load_library, torch.autograd.gradcheck of every op,
# and the reprojection op against a small pure-PyTorch version. Debian's python3-torch is the
# same 1.13 build as libtorch-dev; the script exits 77 (skipped) when it cannot import torch.
add_test(NAME torch_ops_python_gradcheck
         COMMAND ${GEOMLOSS_TORCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_ops_gradcheck.py
                 $<TARGET_FILE:geomloss::torch>)
set_tests_properties(torch_ops_python_gradcheck PROPERTIES SKIP_RETURN_CODE 77 LABELS torch
                     TIMEOUT 120)
