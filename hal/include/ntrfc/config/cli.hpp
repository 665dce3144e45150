// What the host programs' command lines share: a parser (CLI11, Debian's libcli11-dev, compiled
// once in hal/src/config/cli.cpp: it is heavy to compile, and no program includes it) that fails
// in one line with exit status 2, and the --section.field=value overrides of a config schema taken
// from the arguments the parser did not know.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace ntrfc::config {

/// The overrides among the arguments the parser did not know: each "--section.field=value" becomes
/// "section.field=value". "" or the one-line reason.
std::string take_overrides(const std::vector<std::string>& remaining, std::vector<std::string>& overrides);

/// A program's command line: its options and flags, and subcommands with their own.
class CommandLine {
 public:
  /// The program, or one of its subcommands. References stay valid as long as the CommandLine.
  class Command {
   public:
    Command& option(const std::string& name, std::string& value, const std::string& doc);
    Command& option(const std::string& name, double& value, const std::string& doc);
    Command& option(const std::string& name, int& value, const std::string& doc);
    Command& flag(const std::string& name, bool& value, const std::string& doc);
    /// The option added last must be given.
    Command& required();
    /// Arguments it does not know are kept for remaining() (the config overrides) instead of refused.
    Command& allow_extras();
    Command& footer(const std::string& text);
    /// The command was on the command line (a subcommand), or always (the program).
    bool parsed() const;
    std::vector<std::string> remaining() const;

    explicit Command(void* app) : app_(app) {}

   private:
    void* app_;              ///< CLI::App
    void* last_ = nullptr;   ///< CLI::Option added last
  };

  CommandLine(const std::string& program, const std::string& description);
  ~CommandLine();
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  Command& program() { return commands_.front(); }
  Command& subcommand(const std::string& name, const std::string& doc);
  /// At most one subcommand (none is allowed: --help-config, say).
  void at_most_one_subcommand();

  /// Parses; on --help prints it and returns 0, on an error prints one line "PROG: reason (PROG
  /// --help for usage)" and returns 2; -1 when the program goes on.
  int parse(int argc, char** argv);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::deque<Command> commands_;
};

}  // namespace ntrfc::config
