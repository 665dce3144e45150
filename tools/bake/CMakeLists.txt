# ntrfc-bake: a board config as a C++ header for the bare-metal images (tools/ntrfc bake).
find_package(CLI11 REQUIRED)
add_executable(ntrfc-bake main.cpp)
target_link_libraries(ntrfc-bake PRIVATE ntrfc::config ntrfc_sim CLI11::CLI11)
target_compile_options(ntrfc-bake PRIVATE -Wall -Wextra -Wshadow)
