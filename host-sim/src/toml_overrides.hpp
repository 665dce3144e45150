// What the TOML scenario loaders share: command-line overrides merged into the document, and
// the check for sections and fields the loader does not know. Private to host-sim's loaders.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace ntrfc::sim {

/// Parses `path` into `doc`; false with `why` = "line N: reason" on a syntax error or an
/// unreadable file.
bool parse_toml_file(const std::string& path, toml::table& doc, std::string& why);

/// "section.field" names of a loader's fields, in file order.
using FieldNames = std::vector<std::string>;

/// Merges each "section.field=value" into `doc` (a value that is not TOML is taken as a bare
/// string) and records in `origin` where the field's value now comes from. On a malformed or
/// unknown override returns false with `where` and `why` set.
bool apply_overrides(toml::table& doc, const std::vector<std::string>& overrides, const FieldNames& names,
                     std::map<std::string, std::string>& origin, std::string& where, std::string& why);

/// "" if every section and field of `doc` is known, otherwise "name: unknown section|field".
std::string unknown_entry(const toml::table& doc, const FieldNames& names);

/// All of the above: parse `path`, merge the overrides, refuse unknown entries. "" on success,
/// otherwise "WHERE: reason" (the file or the flag).
std::string load_document(const std::string& path, const std::vector<std::string>& overrides, const FieldNames& names,
                          toml::table& doc, std::map<std::string, std::string>& origin);

}  // namespace ntrfc::sim
