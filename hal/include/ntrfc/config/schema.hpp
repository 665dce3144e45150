// One config schema: a table of fields (name, type, unit, range, default, one-line doc) from
// which the board config and both scenario formats are read from TOML, overridden from the
// command line (--section.field=value), validated and documented (--help-config). Host code
// (std::string, toml++ behind the .cpp); the control loop sees the plain structs it fills.
//
// Bad input gets one line: "WHERE: section.field: reason", WHERE the file, or the flag
// ("command line (--section.field)") when the flag's own value is at fault.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace ntrfc::config {

/// An allowed interval of numbers (and of each element of an array), with its wording.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::string note;  ///< appended to the reason, e.g. "(K_F > 0 is unstable, paper Eq. 9)"

  static Range any() { return {}; }
  static Range positive() { return {0, std::numeric_limits<double>::infinity(), true, false, ""}; }
  static Range non_negative() { return {0, std::numeric_limits<double>::infinity(), false, false, ""}; }
  static Range non_positive(const std::string& note = "") { return {-std::numeric_limits<double>::infinity(), 0, false, false, note}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false, ""}; }
  bool contains(double v) const;
  /// "> 0", ">= 0", "<= 0", "in [lo, hi]"; "" for any.
  std::string describe() const;
};

enum class Kind : std::uint8_t { kNumber, kNumbers, kList, kInteger, kBool, kChoice, kText };

/// One field, type-erased over its target struct (Schema<T> below builds them typed).
struct FieldDef {
  std::string section, key;
  Kind kind = Kind::kNumber;
  std::string unit;  ///< the file's unit ("Hz", "in/(lbf s)"); values are stored in SI
  std::string doc;
  std::string default_note;  ///< shown instead of the value when the default is derived ("the arm's")
  Range range;       ///< in the file's unit
  bool required = false;
  double to_si = 1;  ///< file unit -> SI
  int count = 1;     ///< kNumbers: elements; 0: count_of(target)
  bool broadcast = false;  ///< kNumbers: a single number fills every element
  int max_count = 8;       ///< kList
  std::vector<std::string> choices;  ///< kChoice: the words, in the order of their index
  /// Run right after this field is read (or left at its default), before the fields declared after
  /// it: "section.field: reason" or "". What later fields' shapes depend on (an arm from a file).
  std::function<std::string(void*)> then;
  std::function<int(const void*)> count_of;
  // Access to the target. Numbers: the n elements (a vector is resized first).
  std::function<double*(void*, int n)> numbers;
  std::function<int(const void*)> size;  ///< kNumbers/kList: the elements the default holds
  std::function<const double*(const void*)> numbers_const;
  std::function<void(void*, long long)> set_int;
  std::function<long long(const void*)> get_int;
  std::function<void(void*, bool)> set_bool;
  std::function<bool(const void*)> get_bool;
  std::function<void(void*, int)> set_choice;
  std::function<int(const void*)> get_choice;
  std::function<void(void*, const std::string&)> set_text;
  std::function<std::string(const void*)> get_text;

  std::string name() const { return section + "." + key; }
};

class SchemaCore;

/// An array of tables ([[joint]]): each row read with its own schema.
struct TableArrayDef {
  std::string name, doc;
  const SchemaCore* rows = nullptr;
  std::function<void(void*, std::size_t n)> resize;
  std::function<void*(void*, std::size_t i)> row;
  std::function<const void*()> default_row;
};

class SchemaCore {
 public:
  explicit SchemaCore(std::string what) : what_(std::move(what)) {}
  /// Reads `path`, merges `overrides` ("section.field=value", "name[i].field=value"), reads every
  /// field into `target` (which holds the defaults), then runs the cross-field check. "" on
  /// success, otherwise one line.
  std::string load(const std::string& path, const std::vector<std::string>& overrides, void* target) const;
  /// Every field with its type, unit, range, default (read from `defaults`) and doc: a table.
  std::string help(const void* defaults) const;
  /// "section.field" of every field, in declaration order (rows as "name[].field").
  std::vector<std::string> names() const;
  /// The numbers of a target built in code checked against their ranges: "" or "field: reason".
  std::string check_values(const void* target) const;
  const std::vector<FieldDef>& fields() const { return fields_; }
  const std::string& what() const { return what_; }

 protected:
  friend class SchemaReader;
  std::string what_;
  std::vector<FieldDef> fields_;
  std::vector<TableArrayDef> tables_;
  std::function<void(void*)> complete_;               ///< fills what the read values imply (defaults that depend on them)
  std::function<std::string(const void*)> validate_;  ///< "section.field: reason" or ""
};

/// The typed face of a schema over the struct T it fills.
template <class T>
class Schema : public SchemaCore {
 public:
  explicit Schema(std::string what) : SchemaCore(std::move(what)) {}

  /// A number stored in SI: `to_si` converts the file's unit.
  template <class M>
  FieldDef& number(const char* sec, const char* key, M T::*m, const char* unit, Range r, const char* doc, double to_si = 1) {
    return number_at(sec, key, [m](T& t) -> double& { return t.*m; }, unit, std::move(r), doc, to_si);
  }
  /// A number reached through an accessor (a nested member).
  FieldDef& number_at(const char* sec, const char* key, std::function<double&(T&)> at, const char* unit, Range r,
                      const char* doc, double to_si = 1) {
    FieldDef f = base(sec, key, Kind::kNumber, unit, std::move(r), doc);
    f.to_si = to_si;
    f.numbers = [at](void* t, int) { return &at(*static_cast<T*>(t)); };
    f.numbers_const = [at](const void* t) -> const double* { return &at(*const_cast<T*>(static_cast<const T*>(t))); };
    f.size = [](const void*) { return 1; };
    return add(std::move(f));
  }
  /// A fixed array (std::array<double, N>).
  template <std::size_t N>
  FieldDef& array(const char* sec, const char* key, std::array<double, N> T::*m, const char* unit, Range r, const char* doc,
                  double to_si = 1) {
    FieldDef f = base(sec, key, Kind::kNumbers, unit, std::move(r), doc);
    f.to_si = to_si;
    f.count = static_cast<int>(N);
    f.numbers = [m](void* t, int) { return (static_cast<T*>(t)->*m).data(); };
    f.numbers_const = [m](const void* t) { return (static_cast<const T*>(t)->*m).data(); };
    f.size = [](const void*) { return static_cast<int>(N); };
    return add(std::move(f));
  }
  /// One value per axis or joint (a std::vector sized by count_of); a single number fills all.
  FieldDef& per_axis(const char* sec, const char* key, std::vector<double> T::*m, std::function<int(const T&)> count_of,
                     const char* unit, Range r, const char* doc, double to_si = 1) {
    FieldDef f = vector_field(sec, key, m, unit, std::move(r), doc);
    f.to_si = to_si;
    f.kind = Kind::kNumbers;
    f.count = 0;
    f.broadcast = true;
    f.count_of = [count_of](const void* t) { return count_of(*static_cast<const T*>(t)); };
    return add(std::move(f));
  }
  /// A list of any length from 1 to max_count.
  FieldDef& list(const char* sec, const char* key, std::vector<double> T::*m, int max_count, const char* unit, Range r,
                 const char* doc) {
    FieldDef f = vector_field(sec, key, m, unit, std::move(r), doc);
    f.kind = Kind::kList;
    f.max_count = max_count;
    return add(std::move(f));
  }
  template <class I>
  FieldDef& integer(const char* sec, const char* key, I T::*m, long long lo, long long hi, const char* unit, const char* doc) {
    FieldDef f = base(sec, key, Kind::kInteger, unit, Range::closed(static_cast<double>(lo), static_cast<double>(hi)), doc);
    f.set_int = [m](void* t, long long v) { static_cast<T*>(t)->*m = static_cast<I>(v); };
    f.get_int = [m](const void* t) { return static_cast<long long>(static_cast<const T*>(t)->*m); };
    return add(std::move(f));
  }
  FieldDef& flag(const char* sec, const char* key, bool T::*m, const char* doc) {
    FieldDef f = base(sec, key, Kind::kBool, "", Range::any(), doc);
    f.set_bool = [m](void* t, bool v) { static_cast<T*>(t)->*m = v; };
    f.get_bool = [m](const void* t) { return static_cast<const T*>(t)->*m; };
    return add(std::move(f));
  }
  /// One word of `words`, stored as the enum (or int) of the same index.
  template <class E>
  FieldDef& choice(const char* sec, const char* key, E T::*m, std::vector<std::string> words, const char* doc) {
    FieldDef f = base(sec, key, Kind::kChoice, "", Range::any(), doc);
    f.choices = std::move(words);
    f.set_choice = [m](void* t, int i) { static_cast<T*>(t)->*m = static_cast<E>(i); };
    f.get_choice = [m](const void* t) { return static_cast<int>(static_cast<const T*>(t)->*m); };
    return add(std::move(f));
  }
  /// One word of `words` reached through accessors (a nested member, a string).
  FieldDef& choice_at(const char* sec, const char* key, std::vector<std::string> words, std::function<void(T&, int)> set,
                      std::function<int(const T&)> get, const char* doc) {
    FieldDef f = base(sec, key, Kind::kChoice, "", Range::any(), doc);
    f.choices = std::move(words);
    f.set_choice = [set](void* t, int i) { set(*static_cast<T*>(t), i); };
    f.get_choice = [get](const void* t) { return get(*static_cast<const T*>(t)); };
    return add(std::move(f));
  }
  FieldDef& text(const char* sec, const char* key, std::string T::*m, const char* doc) {
    FieldDef f = base(sec, key, Kind::kText, "", Range::any(), doc);
    f.set_text = [m](void* t, const std::string& v) { static_cast<T*>(t)->*m = v; };
    f.get_text = [m](const void* t) { return static_cast<const T*>(t)->*m; };
    return add(std::move(f));
  }
  /// An array of tables, each row read by `rows` into a std::vector<Row>.
  template <class Row>
  void table_array(const char* name, std::vector<Row> T::*m, const Schema<Row>& rows, const char* doc) {
    TableArrayDef d;
    d.name = name;
    d.doc = doc;
    d.rows = &rows;
    d.resize = [m](void* t, std::size_t n) { (static_cast<T*>(t)->*m).resize(n); };
    d.row = [m](void* t, std::size_t i) -> void* { return &(static_cast<T*>(t)->*m)[i]; };
    d.default_row = []() -> const void* {
      static const Row r{};
      return &r;
    };
    tables_.push_back(std::move(d));
  }
  /// After every field is read, before the check: fill defaults that depend on what was read
  /// (e.g. an arm's own values where the file gives none).
  void complete(std::function<void(T&)> c) {
    complete_ = [c](void* t) { c(*static_cast<T*>(t)); };
  }
  /// Runs `fn` right after the field declared last (see FieldDef::then).
  void then(std::function<std::string(T&)> fn) {
    fields_.back().then = [fn](void* t) { return fn(*static_cast<T*>(t)); };
  }
  /// The cross-field check: "section.field: reason" or "".
  void validate(std::function<std::string(const T&)> v) {
    validate_ = [v](const void* t) { return v(*static_cast<const T*>(t)); };
  }

  std::string load(const std::string& path, const std::vector<std::string>& overrides, T& out) const {
    return SchemaCore::load(path, overrides, &out);
  }
  /// Reads a fresh T (its defaults, `source` = path) into `value` only if it loads: `ok`, `error`.
  template <class Load>
  Load load_as(const std::string& path, const std::vector<std::string>& overrides) const {
    Load out;
    T t;
    t.source = path;
    out.error = load(path, overrides, t);
    out.ok = out.error.empty();
    if (out.ok) out.value() = t;
    return out;
  }
  std::string help(const T& defaults = T()) const { return SchemaCore::help(&defaults); }

 private:
  FieldDef base(const char* sec, const char* key, Kind k, const char* unit, Range r, const char* doc) {
    FieldDef f;
    f.section = sec;
    f.key = key;
    f.kind = k;
    f.unit = unit;
    f.range = std::move(r);
    f.doc = doc;
    return f;
  }
  FieldDef vector_field(const char* sec, const char* key, std::vector<double> T::*m, const char* unit, Range r, const char* doc) {
    FieldDef f = base(sec, key, Kind::kList, unit, std::move(r), doc);
    f.numbers = [m](void* t, int n) {
      auto& v = static_cast<T*>(t)->*m;
      v.assign(static_cast<std::size_t>(n), 0.0);
      return v.data();
    };
    f.numbers_const = [m](const void* t) { return (static_cast<const T*>(t)->*m).data(); };
    f.size = [m](const void* t) { return static_cast<int>((static_cast<const T*>(t)->*m).size()); };
    return f;
  }
  FieldDef& add(FieldDef f) {
    fields_.push_back(std::move(f));
    return fields_.back();
  }
};

/// Error lines stay one line: a newline (toml++'s parse errors, a quoted value) becomes \x0A.
std::string one_line(std::string s);

}  // namespace ntrfc::config
