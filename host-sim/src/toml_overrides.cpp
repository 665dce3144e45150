#include "toml_overrides.hpp"

#include <algorithm>
#include <sstream>

namespace ntrfc::sim {

bool parse_toml_file(const std::string& path, toml::table& doc, std::string& why) {
  try {
    doc = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "line " << e.source().begin.line << ": " << e.description();
    why = os.str();
    return false;
  }
  return true;
}

bool apply_overrides(toml::table& doc, const std::vector<std::string>& overrides, const FieldNames& names,
                     std::map<std::string, std::string>& origin, std::string& where, std::string& why) {
  for (const std::string& ov : overrides) {
    const auto eq = ov.find('=');
    const std::string key = ov.substr(0, eq);
    where = "command line (--" + key + ")";
    if (eq == std::string::npos) {
      why = "expected --section.field=value";
      return false;
    }
    const auto dot = key.find('.');
    if (dot == std::string::npos || std::find(names.begin(), names.end(), key) == names.end()) {
      why = key + ": unknown field";
      return false;
    }
    const std::string section = key.substr(0, dot), field = key.substr(dot + 1);
    const std::string value = ov.substr(eq + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + value);
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", value}};  // a bare word: take it as a string
    }
    toml::table* sec = doc[section].as_table();
    if (!sec) {
      doc.insert_or_assign(section, toml::table{});
      sec = doc[section].as_table();
    }
    sec->insert_or_assign(field, *parsed.get("v"));
    origin[key] = where;
  }
  return true;
}

std::string unknown_entry(const toml::table& doc, const FieldNames& names) {
  for (const auto& [sec_name, sec_node] : doc) {
    const std::string sec(sec_name.str());
    const toml::table* t = sec_node.as_table();
    const bool known_sec = std::any_of(names.begin(), names.end(), [&](const std::string& n) {
      return n.compare(0, sec.size() + 1, sec + ".") == 0;
    });
    if (!known_sec || !t) return sec + ": unknown section";
    for (const auto& [key, node] : *t) {
      const std::string name = sec + "." + std::string(key.str());
      if (std::find(names.begin(), names.end(), name) == names.end()) return name + ": unknown field";
    }
  }
  return "";
}

std::string load_document(const std::string& path, const std::vector<std::string>& overrides, const FieldNames& names,
                          toml::table& doc, std::map<std::string, std::string>& origin) {
  std::string where, why;
  if (!parse_toml_file(path, doc, why)) return path + ": " + why;
  if (!apply_overrides(doc, overrides, names, origin, where, why)) return where + ": " + why;
  why = unknown_entry(doc, names);
  return why.empty() ? "" : path + ": " + why;
}

}  // namespace ntrfc::sim
