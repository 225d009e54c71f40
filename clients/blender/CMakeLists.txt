# The Blender add-on (circumplex_blender/) needs no build: Blender loads the
# package as it is (README.md, "Blender"). What is registered here are its
# tests and the import test of edited clips, which run in headless Blender
# (tests/blender/run.py: exit 77, a skip, without a `blender` on PATH):
#   blender_import  circumplex-offline's and the server's edited clips of
#                   each tested rig, imported with Blender's BVH importer
#   blender_addon   the add-on against a real server on a loopback port
# They need the server, circumplex-offline and the Python client's stubs
# built: cmake --build BUILD --target circumplex-server circumplex-offline
# circumplex_python_stubs.
if(NOT CIRCUMPLEX_BUILD_TESTS OR NOT TARGET circumplex_python_stubs OR NOT CIRCUMPLEX_PYTHON)
  return()
endif()

set(blender_test_dir "${PROJECT_SOURCE_DIR}/tests/blender")
# Blender (Debian's) honours PYTHONPATH, but the add-on must find the
# client the way a user's Blender does: CIRCUMPLEX_PYTHONPATH (or the
# add-on's preference, which blender_addon sets from it).
set(client_path "${PROJECT_BINARY_DIR}/clients/python/gen:${PROJECT_SOURCE_DIR}/clients/python")
foreach(test import addon)
  add_test(NAME blender_${test}
           COMMAND "${CIRCUMPLEX_PYTHON}" "${blender_test_dir}/run.py" ${test}_test.py)
  set_tests_properties(blender_${test} PROPERTIES
    ENVIRONMENT "CIRCUMPLEX_PYTHONPATH=${client_path};PYTHONPYCACHEPREFIX=${CMAKE_CURRENT_BINARY_DIR}/pycache;CIRCUMPLEX_SERVER_BINARY=$<TARGET_FILE:circumplex-server>;CIRCUMPLEX_OFFLINE_BINARY=$<TARGET_FILE:circumplex-offline>;CIRCUMPLEX_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    SKIP_RETURN_CODE 77
    TIMEOUT 300)
endforeach()
