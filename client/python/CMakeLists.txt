# Python stubs of proto/smoke/v1 for the scripts in this folder (client/python/README.md),
# generated at build time into ${CMAKE_CURRENT_BINARY_DIR}/gen (put it on PYTHONPATH); nothing
# generated is committed. Needs protoc and grpc_python_plugin (Debian: protobuf-compiler,
# protobuf-compiler-grpc); without the plugin the stubs and the Python test are skipped.
find_program(SMOKE_GRPC_PYTHON_PLUGIN grpc_python_plugin)
find_program(SMOKE_PROTOC_PY protoc)
if(NOT SMOKE_GRPC_PYTHON_PLUGIN OR NOT SMOKE_PROTOC_PY)
  message(STATUS "grpc_python_plugin or protoc not found: no Python stubs (smoke_python_stubs)")
  return()
endif()

set(SMOKE_PYTHON_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen CACHE INTERNAL "Generated Python stubs")
set(proto_dir ${PROJECT_SOURCE_DIR}/proto)
# Every .proto of the package (service.proto imports the others).
file(GLOB protos CONFIGURE_DEPENDS ${proto_dir}/smoke/v1/*.proto)
set(outs)
foreach(proto ${protos})
  get_filename_component(stem ${proto} NAME_WE)
  list(APPEND outs ${SMOKE_PYTHON_GEN}/smoke/v1/${stem}_pb2.py
                   ${SMOKE_PYTHON_GEN}/smoke/v1/${stem}_pb2_grpc.py)
endforeach()
add_custom_command(
  OUTPUT ${outs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SMOKE_PYTHON_GEN}
  COMMAND ${SMOKE_PROTOC_PY}
    --proto_path=${proto_dir}
    --python_out=${SMOKE_PYTHON_GEN}
    --grpc_python_out=${SMOKE_PYTHON_GEN}
    --plugin=protoc-gen-grpc_python=${SMOKE_GRPC_PYTHON_PLUGIN}
    ${protos}
  DEPENDS ${protos}
  COMMENT "protoc (Python) smoke/v1"
  VERBATIM)
add_custom_target(smoke_python_stubs ALL DEPENDS ${outs})
