# The deployment files (deploy/): static checks of every manifest, the systemd unit and the
# Dockerfile, and smoke-health against a real TLS smoke-server. Debian's python3 carries
# python3-yaml and python3-grpcio (scripts/install-deps.sh); a pyenv shim earlier on PATH does
# not, so the interpreter is looked up in /usr/bin first.
find_program(SMOKE_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SMOKE_SYSTEM_PYTHON3)
  find_program(SMOKE_SYSTEM_PYTHON3 python3 REQUIRED)
endif()
find_program(SMOKE_OPENSSL_CLI openssl REQUIRED)

add_test(NAME DeployManifests
  COMMAND ${SMOKE_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.py
          --repo ${PROJECT_SOURCE_DIR} --smoke_server $<TARGET_FILE:smoke-server>)
add_test(NAME DeployHealthCheck
  COMMAND ${SMOKE_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/smoke_health_test.py
          --smoke_server $<TARGET_FILE:smoke-server> --openssl ${SMOKE_OPENSSL_CLI})
set_tests_properties(DeployManifests DeployHealthCheck PROPERTIES LABELS deploy TIMEOUT 180)
