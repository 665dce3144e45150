// What the host programs' command lines share (CLI11, Debian's libcli11-dev): a parse that fails in
// one line with exit status 2, and the --section.field=value overrides of a config schema taken
// from CLI11's remaining arguments.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace ntrfc::config {

/// The overrides among the arguments CLI11 did not know: each "--section.field=value" becomes
/// "section.field=value". "" or the one-line reason.
inline std::string take_overrides(const std::vector<std::string>& remaining, std::vector<std::string>& overrides) {
  for (const std::string& a : remaining) {
    if (a.rfind("--", 0) != 0) return "unexpected argument '" + a + "'";
    const auto eq = a.find('=');
    const std::string key = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    if (key.find('.') == std::string::npos) return "--" + key + ": unknown option";
    if (eq == std::string::npos) return "--" + key + ": expected --section.field=value";
    overrides.push_back(a.substr(2));
  }
  return "";
}

/// Parses; on --help prints it and returns 0, on an error prints one line "PROG: reason (PROG
/// --help for usage)" and returns 2; -1 when the program goes on.
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string why = e.what();
    for (char& c : why)
      if (c == '\n') c = ' ';
    std::fprintf(stderr, "%s: %s (%s --help for usage)\n", app.get_name().c_str(), why.c_str(), app.get_name().c_str());
    return 2;
  }
  return -1;
}

}  // namespace ntrfc::config
