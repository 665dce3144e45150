#include "ntrfc/config/schema.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

namespace ntrfc::config {

std::string one_line(std::string s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7F) {
      out += c;
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", u);
      out += hex;
    }
  }
  return out;
}

namespace {

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string numbers_text(int n) { return std::to_string(n) + (n == 1 ? " number" : " numbers"); }

std::string words(const std::vector<std::string>& w) {
  std::string s;
  for (std::size_t i = 0; i < w.size(); ++i) {
    if (i > 0) s += i + 1 == w.size() ? " or " : ", ";
    s += "\"" + w[i] + "\"";
  }
  return s;
}

}  // namespace

bool Range::contains(double v) const {
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  std::string s;
  if (has_lo && has_hi) s = std::string("in ") + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]");
  else if (has_lo) s = std::string(lo_open ? "> " : ">= ") + fmt(lo);
  else if (has_hi) s = std::string(hi_open ? "< " : "<= ") + fmt(hi);
  return s;
}

/// Reads one document into a target: the fields' types and ranges, unknown entries, the origin of
/// each value (the file or a flag) for the messages.
class SchemaReader {
 public:
  SchemaReader(const std::string& path, std::map<std::string, std::string>& origin) : path_(path), origin_(origin) {}

  /// Where a field's value came from.
  std::string where(const std::string& field) const {
    const auto it = origin_.find(field);
    return it != origin_.end() ? it->second : path_;
  }

  /// "" or "reason" (without the field's name).
  static std::string read_number(const toml::node& n, const FieldDef& f, double& out) {
    if (!n.is_integer() && !n.is_floating_point()) return "must be a number";
    const double v = n.value<double>().value_or(NAN);
    if (!std::isfinite(v)) return "must be finite (got " + fmt(v) + ")";
    if (!f.range.contains(v))
      return "must be " + f.range.describe() + (f.range.note.empty() ? "" : " " + f.range.note) + " (got " + fmt(v) + ")";
    out = v * f.to_si;
    return "";
  }

  static std::string read_field(const FieldDef& f, const toml::node& n, void* t) {
    switch (f.kind) {
      case Kind::kNumber: return read_number(n, f, *f.numbers(t, 1));
      case Kind::kNumbers:
      case Kind::kList: {
        const int want = f.kind == Kind::kList ? -1 : f.count > 0 ? f.count : f.count_of(t);
        const toml::array* a = n.as_array();
        if (!a) {
          if (f.broadcast && (n.is_integer() || n.is_floating_point())) {
            double v = 0;
            const std::string why = read_number(n, f, v);
            if (!why.empty()) return why;
            double* out = f.numbers(t, want);
            for (int i = 0; i < want; ++i) out[i] = v;
            return "";
          }
          if (f.kind == Kind::kList) return "must be an array of 1 to " + std::to_string(f.max_count) + " numbers";
          return f.broadcast ? "must be a number or an array of " + numbers_text(want) + ", one per axis or joint"
                             : "must be an array of " + numbers_text(want);
        }
        const int got = static_cast<int>(a->size());
        if (f.kind == Kind::kList && (got < 1 || got > f.max_count))
          return "must be an array of 1 to " + std::to_string(f.max_count) + " numbers";
        if (f.kind == Kind::kNumbers && got != want)
          return (f.broadcast ? "must be a number or an array of " + numbers_text(want) + ", one per axis or joint"
                              : "must be an array of " + numbers_text(want)) +
                 " (got " + std::to_string(got) + ")";
        double* out = f.numbers(t, got);
        for (int i = 0; i < got; ++i) {
          const std::string why = read_number(*a->get(static_cast<std::size_t>(i)), f, out[i]);
          if (!why.empty()) return "element " + std::to_string(i) + " " + why;
        }
        return "";
      }
      case Kind::kInteger: {
        if (!n.is_integer()) return "must be an integer";
        const long long v = n.value<long long>().value_or(0);
        if (!f.range.contains(static_cast<double>(v)))
          return "must be in [" + std::to_string(static_cast<long long>(f.range.lo)) + ", " +
                 std::to_string(static_cast<long long>(f.range.hi)) + "] (got " + std::to_string(v) + ")";
        f.set_int(t, v);
        return "";
      }
      case Kind::kBool:
        if (!n.is_boolean()) return "must be true or false";
        f.set_bool(t, n.value<bool>().value_or(false));
        return "";
      case Kind::kChoice: {
        if (!n.is_string()) return "must be a string: " + words(f.choices);
        const std::string v = n.value<std::string>().value_or("");
        for (std::size_t i = 0; i < f.choices.size(); ++i) {
          if (f.choices[i] == v) {
            f.set_choice(t, static_cast<int>(i));
            return "";
          }
        }
        return "must be " + words(f.choices) + " (got \"" + v + "\")";
      }
      case Kind::kText:
        if (!n.is_string()) return "must be a string";
        f.set_text(t, n.value<std::string>().value_or(""));
        return "";
    }
    return "unreadable";
  }

  /// Reads the fields of `s` from table `tab` ("" section prefix for rows) into t. "" or the line.
  std::string read_table(const SchemaCore& s, const toml::table& doc, void* t, const std::string& row_prefix,
                         const toml::table* row) const {
    for (const FieldDef& f : s.fields_) {
      const std::string name = row_prefix.empty() ? f.name() : row_prefix + "." + f.key;
      const toml::node* n = nullptr;
      if (row) {
        n = row->get(f.key);
      } else if (const toml::table* sec = doc[f.section].as_table()) {
        n = sec->get(f.key);
      }
      if (!n && f.required) return where(name) + ": " + name + ": missing";
      if (n) {
        const std::string why = read_field(f, *n, t);
        if (!why.empty()) return where(name) + ": " + name + ": " + why;
      }
      if (f.then) {
        const std::string why = f.then(t);
        if (!why.empty()) return where(why.substr(0, why.find_first_of(" :"))) + ": " + why;
      }
    }
    return "";
  }

 private:
  std::string path_;
  std::map<std::string, std::string>& origin_;
};

namespace {

/// The schema's section names, and whether a name is an array of tables.
std::set<std::string> sections_of(const SchemaCore& s) {
  std::set<std::string> out;
  for (const FieldDef& f : s.fields()) out.insert(f.section);
  return out;
}

bool has_field(const SchemaCore& s, const std::string& section, const std::string& key) {
  for (const FieldDef& f : s.fields())
    if (f.section == section && f.key == key) return true;
  return false;
}

}  // namespace

std::string SchemaCore::load(const std::string& path, const std::vector<std::string>& overrides, void* target) const {
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
  } else {
    return one_line(path + ": cannot read the file: " + std::strerror(errno));
  }
  toml::table doc;
  try {
    doc = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ": line " << e.source().begin.line << ": " << e.description();
    return one_line(os.str());
  }
  const std::set<std::string> sections = sections_of(*this);
  auto table_of = [&](const std::string& name) -> const TableArrayDef* {
    for (const TableArrayDef& t : tables_)
      if (t.name == name) return &t;
    return nullptr;
  };

  // The command line's values, merged into the document; each remembers where it came from.
  std::map<std::string, std::string> origin;
  for (const std::string& ov : overrides) {
    const auto eq = ov.find('=');
    const std::string key = ov.substr(0, eq);
    const std::string where = "command line (--" + key + ")";
    if (eq == std::string::npos) return one_line(where + ": expected --section.field=value");
    const auto dot = key.find('.');
    if (dot == std::string::npos) return one_line(where + ": expected --section.field=value");
    const std::string sec = key.substr(0, dot), field = key.substr(dot + 1);
    toml::table parsed;
    try {
      parsed = toml::parse("v = " + ov.substr(eq + 1));
    } catch (const toml::parse_error&) {
      parsed = toml::table{{"v", ov.substr(eq + 1)}};  // a bare word: taken as a string
    }
    toml::table* dest = nullptr;
    const auto bracket = sec.find('[');
    if (bracket != std::string::npos && sec.back() == ']') {
      const std::string name = sec.substr(0, bracket), idx = sec.substr(bracket + 1, sec.size() - bracket - 2);
      const TableArrayDef* ta = table_of(name);
      if (!ta) return one_line(where + ": " + name + ": unknown section");
      if (!has_field(*ta->rows, "", field)) return one_line(where + ": " + key + ": unknown field");
      char* end = nullptr;
      const long i = std::strtol(idx.c_str(), &end, 10);
      toml::array* arr = doc[name].as_array();
      if (idx.empty() || *end != 0 || i < 0 || !arr || static_cast<std::size_t>(i) >= arr->size() ||
          !arr->get(static_cast<std::size_t>(i))->is_table())
        return one_line(where + ": " + key + ": no such [[" + name + "]] table in the file (it has " +
                        std::to_string(arr ? arr->size() : 0) + ")");
      dest = arr->get(static_cast<std::size_t>(i))->as_table();
    } else {
      if (!sections.count(sec)) return one_line(where + ": " + sec + ": unknown section");
      if (!has_field(*this, sec, field)) return one_line(where + ": " + key + ": unknown field");
      if (!doc[sec].as_table()) doc.insert_or_assign(sec, toml::table{});
      dest = doc[sec].as_table();
    }
    dest->insert_or_assign(field, *parsed.get("v"));
    origin[key] = where;
  }

  // Nothing the schema does not know.
  for (const auto& [k, node] : doc) {
    const std::string sec(k.str());
    if (const TableArrayDef* ta = table_of(sec)) {
      const toml::array* arr = node.as_array();
      if (!arr || !arr->is_array_of_tables()) return one_line(path + ": " + sec + ": must be an array of tables [[" + sec + "]]");
      for (std::size_t i = 0; i < arr->size(); ++i) {
        for (const auto& [rk, rv] : *arr->get(i)->as_table()) {
          if (!has_field(*ta->rows, "", std::string(rk.str())))
            return one_line(path + ": " + sec + "[" + std::to_string(i) + "]." + std::string(rk.str()) + ": unknown field");
        }
      }
      continue;
    }
    if (!sections.count(sec)) return one_line(path + ": " + sec + ": unknown section");
    const toml::table* t = node.as_table();
    if (!t) return one_line(path + ": " + sec + ": must be a table [" + sec + "]");
    for (const auto& [fk, fv] : *t) {
      if (!has_field(*this, sec, std::string(fk.str())))
        return one_line(path + ": " + sec + "." + std::string(fk.str()) + ": unknown field");
    }
  }

  SchemaReader reader(path, origin);
  std::string why = reader.read_table(*this, doc, target, "", nullptr);
  if (!why.empty()) return one_line(why);
  for (const TableArrayDef& ta : tables_) {
    const toml::array* arr = doc[ta.name].as_array();
    const std::size_t n = arr ? arr->size() : 0;
    ta.resize(target, n);
    for (std::size_t i = 0; i < n; ++i) {
      why = reader.read_table(*ta.rows, doc, ta.row(target, i), ta.name + "[" + std::to_string(i) + "]",
                              arr->get(i)->as_table());
      if (!why.empty()) return one_line(why);
    }
  }
  if (complete_) complete_(target);
  if (validate_) {
    why = validate_(target);
    if (!why.empty()) {
      const std::string field = why.substr(0, why.find_first_of(" :"));
      return one_line(reader.where(field) + ": " + why);
    }
  }
  return "";
}

namespace {

std::string type_of(const FieldDef& f, const void* defaults) {
  switch (f.kind) {
    case Kind::kNumber: return "number";
    case Kind::kNumbers: {
      const int n = f.count > 0 ? f.count : f.count_of ? f.count_of(defaults) : 0;
      return f.broadcast ? "number or " + std::to_string(n) + " numbers (per axis or joint)" : std::to_string(n) + " numbers";
    }
    case Kind::kList: return "1 to " + std::to_string(f.max_count) + " numbers";
    case Kind::kInteger: return "integer";
    case Kind::kBool: return "true/false";
    case Kind::kChoice: return "word";
    case Kind::kText: return "text";
  }
  return "?";
}

std::string default_of(const FieldDef& f, const void* d) {
  if (!f.default_note.empty()) return f.default_note;
  switch (f.kind) {
    case Kind::kNumber: return fmt(*f.numbers_const(d) / f.to_si);
    case Kind::kNumbers:
    case Kind::kList: {
      const int n = f.size(d);
      if (n == 0) return "(none)";
      const double* v = f.numbers_const(d);
      bool same = true;
      for (int i = 1; i < n; ++i) same = same && v[i] == v[0];
      if (same && f.broadcast) return fmt(v[0] / f.to_si);
      std::string s = "[";
      for (int i = 0; i < n; ++i) s += (i ? ", " : "") + fmt(v[i] / f.to_si);
      return s + "]";
    }
    case Kind::kInteger: return std::to_string(f.get_int(d));
    case Kind::kBool: return f.get_bool(d) ? "true" : "false";
    case Kind::kChoice: {
      const int i = f.get_choice(d);
      return i >= 0 && static_cast<std::size_t>(i) < f.choices.size() ? "\"" + f.choices[static_cast<std::size_t>(i)] + "\"" : "?";
    }
    case Kind::kText: return "\"" + f.get_text(d) + "\"";
  }
  return "";
}

std::string range_of(const FieldDef& f) {
  if (f.kind == Kind::kChoice) return words(f.choices);
  if (f.kind == Kind::kInteger)
    return "[" + std::to_string(static_cast<long long>(f.range.lo)) + ", " + std::to_string(static_cast<long long>(f.range.hi)) + "]";
  std::string r = f.range.describe();
  if (!f.range.note.empty()) r += (r.empty() ? "" : " ") + f.range.note;
  return r.empty() ? "any" : r;
}

void help_rows(const SchemaCore& s, const void* defaults, const std::string& prefix, std::ostringstream& os) {
  for (const FieldDef& f : s.fields()) {
    const std::string name = prefix.empty() ? f.name() : prefix + "." + f.key;
    os << "  " << name << "  (" << type_of(f, defaults);
    if (!f.unit.empty()) os << ", " << f.unit;
    os << ")  range " << range_of(f) << "; default " << default_of(f, defaults) << (f.required ? "; required in the file" : "")
       << "\n      " << f.doc << "\n";
  }
}

}  // namespace

std::string SchemaCore::help(const void* defaults) const {
  std::ostringstream os;
  os << what_ << ": every field, as [section] field in the TOML file or --section.field=value on the command line\n";
  help_rows(*this, defaults, "", os);
  for (const TableArrayDef& ta : tables_) {
    os << "  [[" << ta.name << "]]  " << ta.doc << "; on the command line --" << ta.name << "[i].field=value\n";
    help_rows(*ta.rows, ta.default_row(), ta.name + "[]", os);
  }
  return os.str();
}

std::string SchemaCore::check_values(const void* target) const {
  for (const FieldDef& f : fields_) {
    if (f.kind != Kind::kNumber && f.kind != Kind::kNumbers && f.kind != Kind::kList) continue;
    const int n = f.size(target);
    const double* v = f.numbers_const(target);
    for (int i = 0; i < n; ++i) {
      const double x = v[i] / f.to_si;
      const std::string at = n > 1 ? "element " + std::to_string(i) + " " : "";
      if (!std::isfinite(x)) return f.name() + ": " + at + "must be finite (got " + fmt(x) + ")";
      if (!f.range.contains(x))
        return f.name() + ": " + at + "must be " + f.range.describe() + (f.range.note.empty() ? "" : " " + f.range.note) +
               " (got " + fmt(x) + ")";
    }
  }
  return "";
}

std::vector<std::string> SchemaCore::names() const {
  std::vector<std::string> out;
  for (const FieldDef& f : fields_) out.push_back(f.name());
  for (const TableArrayDef& ta : tables_)
    for (const FieldDef& f : ta.rows->fields()) out.push_back(ta.name + "[]." + f.key);
  return out;
}

}  // namespace ntrfc::config
