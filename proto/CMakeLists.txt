# smoke_proto: the only target that runs protoc. Everything else links it for the generated
# C++ (messages) and gRPC (services) code.
set(SMOKE_PROTO_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/smoke/v1/scenario.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/smoke/v1/frame.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/smoke/v1/service.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/smoke/v1/state.proto
)

set(SMOKE_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${SMOKE_PROTO_OUT})

find_program(SMOKE_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
if(TARGET protobuf::protoc)
  set(SMOKE_PROTOC $<TARGET_FILE:protobuf::protoc>)
else()
  find_program(SMOKE_PROTOC protoc REQUIRED)
endif()

set(SMOKE_PROTO_SRCS)
foreach(proto ${SMOKE_PROTO_FILES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${proto})
  string(REGEX REPLACE "\\.proto$" "" stem ${rel})
  set(outs
    ${SMOKE_PROTO_OUT}/${stem}.pb.cc ${SMOKE_PROTO_OUT}/${stem}.pb.h
    ${SMOKE_PROTO_OUT}/${stem}.grpc.pb.cc ${SMOKE_PROTO_OUT}/${stem}.grpc.pb.h)
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${SMOKE_PROTOC}
      --proto_path=${CMAKE_CURRENT_SOURCE_DIR}
      --cpp_out=${SMOKE_PROTO_OUT}
      --grpc_out=${SMOKE_PROTO_OUT}
      --plugin=protoc-gen-grpc=${SMOKE_GRPC_CPP_PLUGIN}
      ${proto}
    DEPENDS ${proto}
    COMMENT "protoc ${rel}"
    VERBATIM)
  list(APPEND SMOKE_PROTO_SRCS ${outs})
endforeach()

add_library(smoke_proto STATIC ${SMOKE_PROTO_SRCS})
target_include_directories(smoke_proto PUBLIC ${SMOKE_PROTO_OUT})
target_link_libraries(smoke_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
