// ntrfc-bake: a board config, or a 1P scenario's physics, baked into a C++ header for a
// bare-metal image (no file system, no TOML reader on the board). Each file is loaded and checked
// as the Linux board and host-sim load it (every default, every check).
//   ntrfc-bake board CONFIG --joints N --function NAME -o HEADER    config::BakedBoard<N>
//   ntrfc-bake plant1p SCENARIO --function NAME -o HEADER          sim::Station1PPhysics (the R5
//                                                                  plant core's physics and operator)
//   ... --check HEADER instead of -o: exit 1 if HEADER is not what the file bakes to (a stale image)
// Refused input: one line naming the file and the field, exit 2, nothing written.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "ntrfc/config/baked_board_io.hpp"
#include "ntrfc/sim/report_io.hpp"
#include "ntrfc/sim/scenario_1p.hpp"
#include "ntrfc/sim/station_1p.hpp"

namespace {

template <int N>
std::string header_of(const ntrfc::config::BoardConfig& c, const std::string& source, const std::string& function) {
  return ntrfc::config::baked_header<N>(ntrfc::config::bake<N>(c), source, function);
}

/// The physics and operator the R5 plant core runs, as a header.
using ntrfc::config::cpp_literal;

std::string physics_header(const ntrfc::sim::Station1PPhysics& p, const std::string& source, const std::string& function) {
  std::string s;
  s += ntrfc::config::baked_header_opening(source, "#include \"ntrfc/sim/can_station_1p.hpp\"\n");
  s += "inline ntrfc::sim::Station1PPhysics " + function + "() {\n  ntrfc::sim::Station1PPhysics p;\n";
  auto line = [&](const char* name, const std::string& v) { s += std::string("  p.") + name + " = " + v + ";\n"; };
  line("plant.m", cpp_literal(p.plant.m));
  line("plant.c_A", cpp_literal(p.plant.c_A));
  line("plant.k_E", cpp_literal(p.plant.k_E));
  line("plant.c_E", cpp_literal(p.plant.c_E));
  line("plant.L_0", cpp_literal(p.plant.L_0));
  line("plant.contact", "ntrfc::sim::ContactModel(" + std::to_string(static_cast<int>(p.plant.contact)) + ")");
  line("plant.integrator", "ntrfc::sim::Integrator(" + std::to_string(static_cast<int>(p.plant.integrator)) + ")");
  line("plant_step_s", cpp_literal(p.plant_step_s));
  line("kP", cpp_literal(p.kP));
  line("kD", cpp_literal(p.kD));
  line("initial_L_A_m", cpp_literal(p.initial_L_A_m));
  line("op.rate_mps", cpp_literal(p.op.rate_mps));
  line("op.ramp_time_s", cpp_literal(p.op.ramp_time_s));
  line("op.start_time_s", cpp_literal(p.op.start_time_s));
  line("op.hold_time_s", cpp_literal(p.op.hold_time_s));
  s += "  return p;\n}\n\n}  // namespace ntrfc::baked\n";
  return s;
}

/// Writes `header` to `out` (or standard output), or compares it with `check`; the exit status.
int finish(const std::string& header, const std::string& path, const std::string& out, const std::string& check) {
  if (!check.empty()) {
    std::ifstream f(check, std::ios::binary);
    std::stringstream have;
    have << f.rdbuf();
    if (!f || have.str() != header) {
      std::fprintf(stderr, "ntrfc-bake: %s: not what %s bakes to (tools/ntrfc bake)\n", check.c_str(), path.c_str());
      return 1;
    }
    std::fprintf(stderr, "ntrfc-bake: %s: up to date with %s\n", check.c_str(), path.c_str());
    return 0;
  }
  if (out.empty()) {
    std::fputs(header.c_str(), stdout);
    return 0;
  }
  const std::string err = ntrfc::sim::write_file_atomic(out, header);
  if (!err.empty()) {
    std::fprintf(stderr, "ntrfc-bake: %s\n", err.c_str());
    return 1;
  }
  std::fprintf(stderr, "ntrfc-bake: %s: from %s\n", out.c_str(), path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ntrfc-bake: a board config or a 1P scenario as a C++ header for a bare-metal image"};
  app.require_subcommand(1);
  std::string path, function, out, check, source;
  int joints = 1;
  auto common = [&](CLI::App* sub, const char* what) {
    sub->add_option("file", path, what)->required();
    sub->add_option("--function", function, "the C++ function that returns it")->required();
    sub->add_option("--source", source, "the file's name in the header's comment (default: as given)");
    auto* o = sub->add_option("-o,--output", out, "the header to write (default: standard output)");
    auto* k = sub->add_option("--check", check, "compare with this header instead of writing");
    o->excludes(k);
  };
  CLI::App* board = app.add_subcommand("board", "a board config (TOML) as config::BakedBoard<N>");
  common(board, "the board config (TOML)");
  board->add_option("--joints", joints, "the image's joint count (1: the 1P device; 6 or 7: an arm)")->check(CLI::IsMember({1, 6, 7}));
  CLI::App* plant = app.add_subcommand("plant1p", "a 1P scenario's physics and operator as sim::Station1PPhysics");
  common(plant, "the 1P scenario (TOML)");
  CLI11_PARSE(app, argc, argv);
  if (source.empty()) source = path;

  if (plant->parsed()) {
    ntrfc::sim::ScenarioLoad l = ntrfc::sim::load_scenario_1p(path, {});
    if (!l.ok) {
      std::fprintf(stderr, "ntrfc-bake: %s\n", l.error.c_str());
      return 2;
    }
    return finish(physics_header(ntrfc::sim::station_physics(l.scenario), source, function), path, out, check);
  }
  const ntrfc::config::BoardConfigLoad l = ntrfc::config::load_board_config(path);
  if (!l.ok) {
    std::fprintf(stderr, "ntrfc-bake: %s\n", l.error.c_str());
    return 2;
  }
  const std::string why = ntrfc::config::check_bakeable(l.config, joints);
  if (!why.empty()) {
    std::fprintf(stderr, "ntrfc-bake: %s: %s\n", path.c_str(), why.c_str());
    return 2;
  }
  const std::string header = joints == 1   ? header_of<1>(l.config, source, function)
                             : joints == 6 ? header_of<6>(l.config, source, function)
                                           : header_of<7>(l.config, source, function);
  return finish(header, path, out, check);
}
