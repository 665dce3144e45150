// The 6-dof scenario loader: the input, written to a file, through load_scenario_6dof (with
// command-line overrides after a line "%%", see fuzz_support.hpp).
//
// Properties: no exception escapes the loader; it returns either a scenario that passes
// validate_scenario_6dof and names its file, or a one-line error that begins with the file's
// path (or with the command-line flag at fault).
#include "fuzz_support.hpp"
#include "ntrfc/sim/scenario_6dof.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = ntrfc::fuzz::scratch_path(".toml");
  const auto l = ntrfc::fuzz::load_input("load_scenario_6dof", data, size, path, ntrfc::sim::load_scenario_6dof);
  if (l.ok) {
    FUZZ_CHECK(l.error.empty() && l.scenario.source == path);
    const std::string why = ntrfc::sim::validate_scenario_6dof(l.scenario);
    FUZZ_CHECK_MSG(why.empty(), why);
  } else {
    FUZZ_CHECK_MSG(ntrfc::fuzz::loader_error(l.error, path), l.error);
  }
  return 0;
}
