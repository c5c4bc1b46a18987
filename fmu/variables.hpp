// The variable table of an FMU model: one description per variable (name, value reference,
// type, causality, variability, unit, start, where it lives in the model's data). The FMI layer
// reads and writes through it, and describe.cpp writes modelDescription.xml from it, so the two
// cannot disagree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace quadsmc::fmu {

enum class Type { real, integer, boolean, enumeration };
enum class Causality { parameter, input, output, local };

/// An enumeration type of the model (FMI TypeDefinitions): its name and item names, valued 0..n-1.
struct EnumType {
  const char* name;
  std::vector<const char*> items;
};

struct Variable {
  std::string name;
  std::uint32_t vr = 0;
  Type type = Type::real;
  Causality causality = Causality::parameter;
  const char* unit = "";
  std::string description;
  std::size_t offset = 0;       // byte offset of the value in the model's Data
  const EnumType* enum_type = nullptr;
  double min = -1e300, max = 1e300;  // legal range of a parameter or input (checked on set)
  bool positive = false;        // > 0 (strict) for parameters such as mass or dt
  bool allow_inf = false;       // +inf is a legal value (e.g. "never", "no limit")
  bool max_open = false;        // max itself is not legal (an open upper end, e.g. max_tilt < 1.5)
  const char* allowed = nullptr;  // the words of a described interval (parameters.hpp), for the message
  std::size_t alias_of = static_cast<std::size_t>(-1);  // an Integer alias: offset of the enumeration it sets
  int derivative_of = -1;       // a state derivative (model exchange): value reference of its state
};

/// Builds a table against a prototype Data object so that offsets come from real members.
template <class Data> class TableBuilder {
 public:
  explicit TableBuilder(const Data& prototype) : base_(reinterpret_cast<const char*>(&prototype)) {}

  Variable& add(const std::string& name, const void* member, Type type, Causality causality, const char* unit,
                const std::string& description) {
    Variable v;
    v.name = name;
    v.vr = static_cast<std::uint32_t>(table_.size());
    v.type = type;
    v.causality = causality;
    v.unit = unit;
    v.description = description;
    v.offset = static_cast<std::size_t>(reinterpret_cast<const char*>(member) - base_);
    table_.push_back(v);
    return table_.back();
  }
  Variable& real(const std::string& name, const double& member, Causality c, const char* unit, const std::string& desc) {
    return add(name, &member, Type::real, c, unit, desc);
  }
  /// Three variables name[0..2] for a 3-vector stored contiguously from `first`.
  void real3(const std::string& name, const double* first, Causality c, const char* unit, const std::string& desc,
             bool positive = false, double min = -1e300, double max = 1e300) {
    for (int i = 0; i < 3; ++i) {
      Variable& v = add(name + "[" + std::to_string(i) + "]", first + i, Type::real, c, unit, desc);
      v.positive = positive;
      v.min = min;
      v.max = max;
    }
  }
  Variable& integer(const std::string& name, const int& member, Causality c, const std::string& desc) {
    return add(name, &member, Type::integer, c, "", desc);
  }
  Variable& boolean(const std::string& name, const bool& member, Causality c, const std::string& desc) {
    return add(name, &member, Type::boolean, c, "", desc);
  }
  /// An enumeration parameter and, in `alias` (an int that starts at -1), its Integer alias
  /// "<name>_index" for importers that only set Real, Integer and Boolean variables: -1 keeps
  /// the enumeration's value, 0..n-1 replaces it at the end of initialization.
  void enumeration(const std::string& name, const int& member, const EnumType& e, const std::string& desc, const int& alias) {
    const std::size_t at_enum = table_.size();
    {
      Variable& v = add(name, &member, Type::enumeration, Causality::parameter, "", desc);
      v.enum_type = &e;
      v.min = 0;
      v.max = static_cast<double>(e.items.size()) - 1;
    }
    std::string values;
    for (std::size_t i = 0; i < e.items.size(); ++i) values += (i ? ", " : "") + std::to_string(i) + " " + e.items[i];
    Variable& a = add(name + "_index", &alias, Type::integer, Causality::parameter, "",
                      "Integer alias of " + name + ": -1 keeps it, else " + values);
    a.min = -1;
    a.max = static_cast<double>(e.items.size()) - 1;
    a.alias_of = table_[at_enum].offset;
  }

  /// Value reference of the variable called `name` added so far.
  std::uint32_t find(const std::string& name) const {
    for (const auto& v : table_)
      if (v.name == name) return v.vr;
    return static_cast<std::uint32_t>(-1);
  }

  std::vector<Variable> take() { return std::move(table_); }

 private:
  const char* base_;
  std::vector<Variable> table_;
};

/// Reads or writes the value of variable v in a Data object.
template <class V, class Data> V& at(Data& d, const Variable& v) {
  return *reinterpret_cast<V*>(reinterpret_cast<char*>(&d) + v.offset);
}
template <class V, class Data> const V& at(const Data& d, const Variable& v) {
  return *reinterpret_cast<const V*>(reinterpret_cast<const char*>(&d) + v.offset);
}

/// A deterministic token from the model name and its variable table (FMI 2 guid, FMI 3
/// instantiationToken): any change to the table changes it.
inline std::string table_token(const char* model, const std::vector<Variable>& table) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  const auto mix = [&h](const std::string& s) {
    for (unsigned char c : s) { h ^= c; h *= 1099511628211ull; }
  };
  mix(model);
  for (const auto& v : table) mix(v.name + "/" + std::to_string(static_cast<int>(v.type)) + std::to_string(static_cast<int>(v.causality)));
  char buf[64];
  std::snprintf(buf, sizeof(buf), "{quadsmc-%016llx}", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace quadsmc::fmu
