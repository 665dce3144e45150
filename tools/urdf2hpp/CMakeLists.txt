# ntrfc-urdf2hpp: a URDF's chain as a constexpr header for the bare-metal images (tools/ntrfc urdf2hpp).
find_package(CLI11 REQUIRED)
add_executable(ntrfc-urdf2hpp main.cpp)
target_link_libraries(ntrfc-urdf2hpp PRIVATE ntrfc::urdf CLI11::CLI11)
target_compile_options(ntrfc-urdf2hpp PRIVATE -Wall -Wextra -Wshadow)
