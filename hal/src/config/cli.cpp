#include "ntrfc/config/cli.hpp"

#include <cstdio>

#include <CLI/CLI.hpp>

namespace ntrfc::config {

std::string take_overrides(const std::vector<std::string>& remaining, std::vector<std::string>& overrides) {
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

namespace {
CLI::App& app_of(void* p) { return *static_cast<CLI::App*>(p); }
}  // namespace

using Command = CommandLine::Command;

Command& Command::option(const std::string& name, std::string& value, const std::string& doc) {
  last_ = app_of(app_).add_option(name, value, doc);
  return *this;
}
Command& Command::option(const std::string& name, double& value, const std::string& doc) {
  last_ = app_of(app_).add_option(name, value, doc);
  return *this;
}
Command& Command::option(const std::string& name, int& value, const std::string& doc) {
  last_ = app_of(app_).add_option(name, value, doc);
  return *this;
}
Command& Command::flag(const std::string& name, bool& value, const std::string& doc) {
  last_ = app_of(app_).add_flag(name, value, doc);
  return *this;
}
Command& Command::required() {
  if (last_) static_cast<CLI::Option*>(last_)->required();
  return *this;
}
Command& Command::allow_extras() {
  app_of(app_).allow_extras();
  return *this;
}
Command& Command::footer(const std::string& text) {
  app_of(app_).footer(text);
  return *this;
}
bool Command::parsed() const { return app_of(app_).parsed(); }
std::vector<std::string> Command::remaining() const { return app_of(app_).remaining(); }

struct CommandLine::Impl {
  CLI::App app;
  Impl(const std::string& program, const std::string& description) : app(description, program) {}
};

CommandLine::CommandLine(const std::string& program, const std::string& description)
    : impl_(std::make_unique<Impl>(program, description)) {
  commands_.emplace_back(&impl_->app);
}
CommandLine::~CommandLine() = default;

Command& CommandLine::subcommand(const std::string& name, const std::string& doc) {
  commands_.emplace_back(impl_->app.add_subcommand(name, doc));
  return commands_.back();
}

void CommandLine::at_most_one_subcommand() { impl_->app.require_subcommand(0, 1); }

int CommandLine::parse(int argc, char** argv) {
  CLI::App& app = impl_->app;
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
