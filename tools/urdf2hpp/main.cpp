// ntrfc-urdf2hpp: an arm's URDF as a C++ header of constexpr data, for the builds without an XML
// parser (the bare-metal images). The header's chain equals what the board and the laboratory load
// from the same file, bit for bit (tests/hal/test_urdf_arm.cpp).
//   ntrfc-urdf2hpp FILE --base B --tip T [--sensor S] [--control M] [--name NAME] [-o OUT]
// Refused input: one line naming the file and the element, exit 2, nothing written.
#include <cstdio>
#include <fstream>
#include <string>

#include <CLI/CLI.hpp>

#include "ntrfc/config/urdf_arm.hpp"

int main(int argc, char** argv) {
  CLI::App app{"ntrfc-urdf2hpp: an arm's URDF as a constexpr C++ header of its chain (for bare-metal images)"};
  ntrfc::config::UrdfChainSpec spec;
  std::string name, out;
  app.add_option("urdf", spec.path, "the URDF file")->required();
  app.add_option("--base", spec.base_link, "the chain's base link")->required();
  app.add_option("--tip", spec.tip_link, "the tip link (the flange)")->required();
  app.add_option("--sensor", spec.sensor_link, "the F/T sensor's link, fixed to the tip (default: the tip)");
  app.add_option("--control", spec.control_link, "the control frame's link, fixed to the tip (default: none)");
  app.add_option("--name", name, "the C++ name of the arm (default: the robot's name)");
  app.add_option("-o,--output", out, "the header to write (default: standard output)");
  CLI11_PARSE(app, argc, argv);

  const ntrfc::config::UrdfArmLoad r = ntrfc::config::load_urdf_arm(spec);
  if (!r.ok) {
    std::fprintf(stderr, "ntrfc-urdf2hpp: %s\n", r.error.c_str());
    return 2;
  }
  if (name.empty()) name = r.value.robot_name;
  bool identifier = !name.empty() && !(name[0] >= '0' && name[0] <= '9');
  for (char c : name) identifier = identifier && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
  if (!identifier) {
    std::fprintf(stderr, "ntrfc-urdf2hpp: --name: \"%s\" is not a C++ identifier (give --name)\n", name.c_str());
    return 2;
  }
  const std::string header = ntrfc::config::urdf_chain_header(r.value, name, spec.path, spec);
  if (out.empty()) {
    std::fputs(header.c_str(), stdout);
    return 0;
  }
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << header;
    if (!f.flush()) {
      std::remove(tmp.c_str());
      std::fprintf(stderr, "ntrfc-urdf2hpp: %s: cannot write\n", out.c_str());
      return 1;
    }
  }
  if (std::rename(tmp.c_str(), out.c_str()) != 0) {
    std::remove(tmp.c_str());
    std::fprintf(stderr, "ntrfc-urdf2hpp: %s: cannot write\n", out.c_str());
    return 1;
  }
  std::fprintf(stderr, "ntrfc-urdf2hpp: %s: %d joints of \"%s\" (%s -> %s)\n", out.c_str(), r.value.arm.dof,
               r.value.robot_name.c_str(), spec.base_link.c_str(), spec.tip_link.c_str());
  return 0;
}
