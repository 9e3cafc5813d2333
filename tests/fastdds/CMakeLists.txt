# The Fast DDS test peer (see peer.cpp). Type support is generated at build time by fastddsgen from
# vsr.idl into the build directory, so nothing generated is kept in the repository.
cmake_minimum_required(VERSION 3.16)
project(vsr_fastdds_peer CXX)
set(CMAKE_CXX_STANDARD 14)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

# Debian bookworm: libfastrtps-dev 2.9, libfastcdr-dev 1.0, fastddsgen 2.3 (they belong together).
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(GEN_SRCS ${GEN}/vsr.cxx ${GEN}/vsrPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${GEN_SRCS} ${GEN}/vsr.h ${GEN}/vsrPubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN}
  COMMAND ${FASTDDSGEN} -replace -d ${GEN} ${CMAKE_CURRENT_SOURCE_DIR}/vsr.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vsr.idl
  COMMENT "fastddsgen vsr.idl")

add_executable(fastdds_peer peer.cpp ${GEN_SRCS})
target_include_directories(fastdds_peer PRIVATE ${GEN})
target_link_libraries(fastdds_peer fastrtps fastcdr)
