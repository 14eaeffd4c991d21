file(GLOB HMPC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(hmpc_cli ${HMPC_APP_SOURCES})
set_target_properties(hmpc_cli PROPERTIES OUTPUT_NAME hmpc
                      INSTALL_RPATH "$ORIGIN/${HMPC_BIN_TO_LIB}")
target_compile_options(hmpc_cli PRIVATE ${HMPC_WARNINGS} ${HMPC_PATH_MAPS})
# Shipped robots/, tasks/ and python/ are found relative to the working
# directory first, then in hmpc::data_dir() (hmpc/io/data.hpp).
target_link_libraries(hmpc_cli PRIVATE hmpc::hmpc CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS hmpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
