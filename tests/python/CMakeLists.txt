# The Python client (client/python/smoke_scenario.py) against a real smoke-server process. Needs
# the generated stubs (client/python/CMakeLists.txt) and a python3 with Debian's python3-grpcio
# and python3-protobuf; the test is left out, with a message, when either is missing.
if(NOT TARGET smoke_python_stubs)
  message(STATUS "Python stubs not generated: no PythonClient test")
  return()
endif()
# Debian's interpreter first: python3-grpcio installs there, not into a pyenv or venv python.
find_program(SMOKE_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(SMOKE_PYTHON3 NAMES python3)
execute_process(COMMAND ${SMOKE_PYTHON3} -c "import grpc, google.protobuf"
  RESULT_VARIABLE smoke_python_grpc_missing OUTPUT_QUIET ERROR_QUIET)
if(NOT SMOKE_PYTHON3 OR smoke_python_grpc_missing)
  message(STATUS "python3 with grpc and protobuf not found (apt-get install python3-grpcio "
                 "python3-protobuf): no PythonClient test")
  return()
endif()
add_test(NAME PythonClient.SmokeScenarioScript
  COMMAND ${SMOKE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/smoke_scenario_test.py
    $<TARGET_FILE:smoke-server> ${PROJECT_SOURCE_DIR}/client/python/smoke_scenario.py
    ${SMOKE_PYTHON_GEN})
set_tests_properties(PythonClient.SmokeScenarioScript PROPERTIES LABELS client TIMEOUT 300)
