# serve/: the world as a server (docs/serve.md): camera, PTZ and character clients over gRPC, the
# lockstep, the session log that `synmov replay` reads. The protocol is one versioned file,
# proto/synmov_serve/v1/serve.proto; its C++ code is generated here at build time by protoc and
# grpc_cpp_plugin (Debian: protobuf-compiler, protobuf-compiler-grpc, libgrpc++-dev).
#
# Optional: without gRPC or protobuf the module is skipped with a STATUS message and the rest of
# the project builds as before (the program then has no serve and replay commands).
find_package(Protobuf QUIET)
find_package(gRPC CONFIG QUIET)
find_program(SYNMOV_GRPC_CPP_PLUGIN grpc_cpp_plugin)
if(NOT Protobuf_FOUND OR NOT gRPC_FOUND OR NOT SYNMOV_GRPC_CPP_PLUGIN OR NOT TARGET protobuf::protoc)
  message(STATUS "serve: gRPC, protobuf or grpc_cpp_plugin not found (Debian: libgrpc++-dev "
                 "protobuf-compiler-grpc): skipping serve/ (no synmov serve, no synmov replay)")
  return()
endif()

set(_proto ${CMAKE_CURRENT_SOURCE_DIR}/proto/synmov_serve/v1/serve.proto)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(_gen_files ${_gen}/synmov_serve/v1/serve.pb.cc ${_gen}/synmov_serve/v1/serve.pb.h
               ${_gen}/synmov_serve/v1/serve.grpc.pb.cc ${_gen}/synmov_serve/v1/serve.grpc.pb.h)
add_custom_command(OUTPUT ${_gen_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
  COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}/proto --cpp_out=${_gen}
          --grpc_out=${_gen} --plugin=protoc-gen-grpc=${SYNMOV_GRPC_CPP_PLUGIN} ${_proto}
  DEPENDS ${_proto}
  COMMENT "serve: protoc + grpc_cpp_plugin on serve.proto")

synmov_module(serve
  SOURCES src/server.cpp src/session_log.cpp src/frame_codec.cpp ${_gen}/synmov_serve/v1/serve.pb.cc
          ${_gen}/synmov_serve/v1/serve.grpc.pb.cc
  DEPS synmov::world
  PRIVATE_DEPS gRPC::grpc++ protobuf::libprotobuf nlohmann_json::nlohmann_json)
# The generated code is not ours: no project warnings on it (SYSTEM include for its headers).
set_source_files_properties(${_gen}/synmov_serve/v1/serve.pb.cc
  ${_gen}/synmov_serve/v1/serve.grpc.pb.cc PROPERTIES COMPILE_OPTIONS "-w")
target_include_directories(synmov_serve SYSTEM PRIVATE ${_gen})
# The generated headers for the tests and the load run, which talk to the server as clients.
add_library(synmov_serve_proto INTERFACE)
target_include_directories(synmov_serve_proto SYSTEM INTERFACE ${_gen})
target_link_libraries(synmov_serve_proto INTERFACE gRPC::grpc++ protobuf::libprotobuf)
# Where the Python client's stubs are generated (tests/python, python/synmov_client).
set(SYNMOV_SERVE_PROTO ${_proto} CACHE INTERNAL "serve.proto")

# The Python client's stubs (serve/python/synmov_serve_client.py imports synmov_serve.v1), made at
# build time by protoc and grpc_python_plugin into <build>/serve/python (Debian:
# protobuf-compiler-grpc; the client runs on python3-grpcio and python3-protobuf).
find_program(SYNMOV_GRPC_PYTHON_PLUGIN grpc_python_plugin)
if(SYNMOV_GRPC_PYTHON_PLUGIN)
  set(_py ${CMAKE_CURRENT_BINARY_DIR}/python)
  set(_py_files ${_py}/synmov_serve/v1/serve_pb2.py ${_py}/synmov_serve/v1/serve_pb2_grpc.py)
  add_custom_command(OUTPUT ${_py_files}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_py}/synmov_serve/v1
    COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR}/proto --python_out=${_py}
            --grpc_out=${_py} --plugin=protoc-gen-grpc=${SYNMOV_GRPC_PYTHON_PLUGIN} ${_proto}
    COMMAND ${CMAKE_COMMAND} -E touch ${_py}/synmov_serve/__init__.py ${_py}/synmov_serve/v1/__init__.py
    DEPENDS ${_proto}
    COMMENT "serve: protoc + grpc_python_plugin on serve.proto")
  add_custom_target(synmov_serve_python ALL DEPENDS ${_py_files})
  set(SYNMOV_SERVE_PYTHONPATH "${_py}:${CMAKE_CURRENT_SOURCE_DIR}/python" CACHE INTERNAL
    "Where the Python client and its stubs are")
endif()
