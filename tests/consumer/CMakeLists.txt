# A project outside hmpc that uses an installed hmpc, as a user would:
# built and run by tests/install/install_test.cmake against a fresh install.
cmake_minimum_required(VERSION 3.22)
project(hmpc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(hmpc CONFIG REQUIRED)
message(STATUS "hmpc_consumer: hmpc ${hmpc_VERSION} from ${hmpc_DIR}")

add_executable(hmpc_consumer main.cpp)
target_compile_options(hmpc_consumer PRIVATE -Wall -Wextra)
target_link_libraries(hmpc_consumer PRIVATE hmpc::hmpc)
