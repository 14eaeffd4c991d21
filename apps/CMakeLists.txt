file(GLOB HMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(hmpc_cli ${HMPC_APP_SOURCES})
set_target_properties(hmpc_cli PROPERTIES OUTPUT_NAME hmpc)
target_compile_options(hmpc_cli PRIVATE ${HMPC_WARNINGS})
# Shipped robots/, tasks/ and python/ are found relative to the working
# directory first, then to the source tree this binary was built from.
target_compile_definitions(hmpc_cli PRIVATE HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(hmpc_cli PRIVATE hmpc::hmpc CLI11::CLI11 nlohmann_json::nlohmann_json)
