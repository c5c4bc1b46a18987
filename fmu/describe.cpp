// Writes modelDescription.xml of one model from its variable table (the one the FMU code uses):
//   describe <fmi-version 2|3> <output file>
#include QUADSMC_FMU_MODEL_HEADER

#include <cmath>
#include <cstdlib>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <set>
#include <sstream>
#include <string>

using namespace quadsmc::fmu;
using Model = QUADSMC_FMU_MODEL;

namespace {

std::string xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string number(double v) {
  // "INF" is valid xs:double, but FMI Library (under PyFMI and others) rejects the whole file
  // for it. Infinity here means "never" or "no limit", which the largest double means as well.
  if (std::isinf(v)) v = v > 0 ? std::numeric_limits<double>::max() : -std::numeric_limits<double>::max();
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

const char* causality(Causality c) {
  switch (c) {
    case Causality::parameter: return "parameter";
    case Causality::input: return "input";
    case Causality::output: return "output";
    case Causality::local: return "local";
  }
  return "local";
}

std::string start_value(const Variable& v) {
  static const Model::Data defaults;  // start values are the Data defaults, i.e. the library's
  switch (v.type) {
    case Type::real: return number(at<double>(defaults, v));
    case Type::integer:
    case Type::enumeration: return std::to_string(at<int>(defaults, v));
    case Type::boolean: return at<bool>(defaults, v) ? "true" : "false";
  }
  return "0";
}

std::set<const EnumType*> enum_types() {
  std::set<const EnumType*> s;
  for (const auto& v : Model::variables())
    if (v.enum_type) s.insert(v.enum_type);
  return s;
}

std::string units_block() {
  std::set<std::string> units;
  for (const auto& v : Model::variables())
    if (v.unit && v.unit[0]) units.insert(v.unit);
  units.insert("s");
  std::ostringstream o;
  o << "  <UnitDefinitions>\n";
  for (const auto& u : units) o << "    <Unit name=\"" << xml(u) << "\"/>\n";
  o << "  </UnitDefinitions>\n";
  return o.str();
}

/// The same in both FMI versions: the log categories the FMU uses and the default experiment.
std::string log_categories_and_experiment() {
  return "  <LogCategories>\n    <Category name=\"logEvents\" description=\"initialization and events\"/>\n"
         "    <Category name=\"logStatusWarning\"/>\n    <Category name=\"logStatusDiscard\"/>\n"
         "    <Category name=\"logStatusError\"/>\n  </LogCategories>\n"
         "  <DefaultExperiment startTime=\"0\" stopTime=\"10\" tolerance=\"1e-08\" stepSize=\"0.001\"/>\n";
}

/// UTC build time in xs:dateTime form; SOURCE_DATE_EPOCH (reproducible builds) takes precedence.
std::string generation_time() {
  std::time_t t = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH")) t = static_cast<std::time_t>(std::strtoll(epoch, nullptr, 10));
  std::tm utc{};
  gmtime_r(&t, &utc);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf;
}

/// Value reference of the variable called `name`.
unsigned vr_of(const std::string& name) {
  for (const auto& v : Model::variables())
    if (v.name == name) return v.vr;
  std::cerr << "describe: no variable " << name << "\n";
  std::exit(1);
}

/// Value reference of continuous state i (the i-th state output, x..r3).
unsigned state_vr(int i) {
  for (const auto& v : Model::variables())
    if (v.derivative_of >= 0 && i-- == 0) return static_cast<unsigned>(v.derivative_of);
  std::exit(1);
}

/// " dependencies=... dependenciesKind=..." from value references (sorted, FMI 2 wants indices in order).
std::string dependency_list(std::set<unsigned> vrs, unsigned base) {
  std::ostringstream deps, kinds;
  bool first = true;
  for (unsigned vr : vrs) {
    deps << (first ? "" : " ") << vr + base;
    kinds << (first ? "" : " ") << "dependent";
    first = false;
  }
  std::string r = " dependencies=\"" + deps.str() + "\"";
  if (!first) r += " dependenciesKind=\"" + kinds.str() + "\"";
  return r;
}

/// Model exchange: the states and inputs a derivative reads (the model's derivative_reads);
/// at initialization also the parameters (the initial state and the vehicle).
template <class M = Model> std::string derivative_dependencies(const Variable& der, bool initial, unsigned base) {
  std::set<unsigned> vrs;
  if constexpr (M::model_exchange) {
    int i = 0;
    while (state_vr(i) != static_cast<unsigned>(der.derivative_of)) ++i;
    const auto reads = M::derivative_reads(i);
    for (const auto& name : reads.inputs) vrs.insert(vr_of(name));
    if (initial) {
      for (const auto& v : M::variables())
        if (v.causality == Causality::parameter) vrs.insert(v.vr);
    } else {
      for (int s : reads.states) vrs.insert(state_vr(s));
    }
  }
  return dependency_list(vrs, base);
}

/// An output's dependencies during a run: the inputs it follows without a doStep and, in
/// model exchange, the continuous states it reads.
template <class M = Model> std::string run_dependencies(const Variable& out, unsigned base) {
  std::set<unsigned> vrs;
  for (const auto& v : M::variables())
    if (v.causality == Causality::input && M::feeds_through(out, v)) vrs.insert(v.vr);
  if constexpr (M::model_exchange)
    for (int s : M::output_state_reads(out)) vrs.insert(state_vr(s));
  return dependency_list(vrs, base);
}

/// An output's dependencies at initialization (docs/design.md#fmu-semantics): the parameters and the
/// inputs the model's initial_dependency lists (the first outputs are computed from them).
std::string initial_dependencies(const Variable& out, unsigned base) {
  std::set<unsigned> vrs;
  for (const auto& v : Model::variables())
    if ((v.causality == Causality::parameter || v.causality == Causality::input) && Model::initial_dependency(out, v)) vrs.insert(v.vr);
  return dependency_list(vrs, base);
}

void fmi2(std::ostream& o) {
  const auto& table = Model::variables();
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"" << Model::identifier << "\" guid=\""
    << table_token(Model::identifier, table) << "\"\n  description=\"" << xml(Model::description)
    << "\"\n  generationTool=\"quadsmc " << quadsmc::version << "\" generationDateAndTime=\"" << generation_time()
    << "\" variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n"
    << (Model::model_exchange ? std::string("  <ModelExchange modelIdentifier=\"") + Model::identifier +
                                     "\" completedIntegratorStepNotNeeded=\"true\" canGetAndSetFMUstate=\"true\""
                                     " canSerializeFMUstate=\"true\" canNotUseMemoryManagementFunctions=\"true\"/>\n"
                               : std::string())
    << "  <CoSimulation modelIdentifier=\"" << Model::identifier << "\" canHandleVariableCommunicationStepSize=\"true\""
    << " canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" canNotUseMemoryManagementFunctions=\"true\"/>\n";
  o << units_block();
  o << "  <TypeDefinitions>\n";
  for (const EnumType* e : enum_types()) {
    o << "    <SimpleType name=\"" << e->name << "\">\n      <Enumeration>\n";
    for (std::size_t i = 0; i < e->items.size(); ++i)
      o << "        <Item name=\"" << e->items[i] << "\" value=\"" << i << "\"/>\n";
    o << "      </Enumeration>\n    </SimpleType>\n";
  }
  o << "  </TypeDefinitions>\n";
  o << log_categories_and_experiment();
  o << "  <ModelVariables>\n";
  for (const auto& v : table) {
    const bool param = v.causality == Causality::parameter;
    const bool input = v.causality == Causality::input;
    o << "    <ScalarVariable name=\"" << xml(v.name) << "\" valueReference=\"" << v.vr << "\" description=\""
      << xml(v.description) << "\" causality=\"" << causality(v.causality) << "\" variability=\""
      << (param ? "fixed" : (v.type == Type::real ? "continuous" : "discrete")) << "\"";
    if (param) o << " initial=\"exact\"";
    o << ">\n      ";
    const bool has_start = param || input;
    switch (v.type) {
      case Type::real:
        o << "<Real";
        if (v.unit && v.unit[0]) o << " unit=\"" << xml(v.unit) << "\"";
        if (v.derivative_of >= 0) o << " derivative=\"" << v.derivative_of + 1 << "\"";
        break;
      case Type::integer: o << "<Integer"; break;
      case Type::boolean: o << "<Boolean"; break;
      case Type::enumeration: o << "<Enumeration declaredType=\"" << v.enum_type->name << "\""; break;
    }
    if (has_start) o << " start=\"" << start_value(v) << "\"";
    o << "/>\n    </ScalarVariable>\n";
  }
  o << "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n";
  for (const auto& v : table)
    if (v.causality == Causality::output) o << "      <Unknown index=\"" << v.vr + 1 << "\"" << run_dependencies(v, 1) << "/>\n";
  o << "    </Outputs>\n";
  if (Model::model_exchange) {
    o << "    <Derivatives>\n";
    for (const auto& v : table)
      if (v.derivative_of >= 0) o << "      <Unknown index=\"" << v.vr + 1 << "\"" << derivative_dependencies(v, false, 1) << "/>\n";
    o << "    </Derivatives>\n";
  }
  o << "    <InitialUnknowns>\n";
  for (const auto& v : table) {
    if (v.causality == Causality::output) o << "      <Unknown index=\"" << v.vr + 1 << "\"" << initial_dependencies(v, 1) << "/>\n";
    if (v.derivative_of >= 0) o << "      <Unknown index=\"" << v.vr + 1 << "\"" << derivative_dependencies(v, true, 1) << "/>\n";
  }
  o << "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n";
}

void fmi3(std::ostream& o) {
  const auto& table = Model::variables();
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<fmiModelDescription fmiVersion=\"3.0\" modelName=\"" << Model::identifier << "\" instantiationToken=\""
    << table_token(Model::identifier, table) << "\"\n  description=\"" << xml(Model::description)
    << "\"\n  generationTool=\"quadsmc " << quadsmc::version << "\" generationDateAndTime=\"" << generation_time()
    << "\" variableNamingConvention=\"structured\">\n"
    << (Model::model_exchange ? std::string("  <ModelExchange modelIdentifier=\"") + Model::identifier +
                                     "\" needsCompletedIntegratorStep=\"false\" canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\"/>\n"
                               : std::string())
    << "  <CoSimulation modelIdentifier=\"" << Model::identifier << "\" canHandleVariableCommunicationStepSize=\"true\""
    << " canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" providesIntermediateUpdate=\"false\"/>\n";
  o << units_block();
  o << "  <TypeDefinitions>\n";
  for (const EnumType* e : enum_types()) {
    o << "    <EnumerationType name=\"" << e->name << "\">\n";
    for (std::size_t i = 0; i < e->items.size(); ++i)
      o << "      <Item name=\"" << e->items[i] << "\" value=\"" << i << "\"/>\n";
    o << "    </EnumerationType>\n";
  }
  o << "  </TypeDefinitions>\n";
  o << log_categories_and_experiment();
  o << "  <ModelVariables>\n";
  // FMI 3 needs its independent variable; its value reference follows the table's.
  o << "    <Float64 name=\"time\" valueReference=\"" << table.size()
    << "\" causality=\"independent\" variability=\"continuous\" description=\"simulation time\" unit=\"s\"/>\n";
  for (const auto& v : table) {
    const bool param = v.causality == Causality::parameter;
    const char* tag = v.type == Type::real ? "Float64" : v.type == Type::boolean ? "Boolean" : v.type == Type::integer ? "Int32" : "Enumeration";
    o << "    <" << tag << " name=\"" << xml(v.name) << "\" valueReference=\"" << v.vr << "\" description=\""
      << xml(v.description) << "\" causality=\"" << causality(v.causality) << "\" variability=\""
      << (param ? "fixed" : (v.type == Type::real ? "continuous" : "discrete")) << "\"";
    if (v.type == Type::enumeration) o << " declaredType=\"" << v.enum_type->name << "\"";
    if (v.type == Type::real && v.unit && v.unit[0]) o << " unit=\"" << xml(v.unit) << "\"";
    if (v.derivative_of >= 0) o << " derivative=\"" << v.derivative_of << "\"";
    if (param || v.causality == Causality::input) o << " start=\"" << start_value(v) << "\"";
    o << "/>\n";
  }
  o << "  </ModelVariables>\n  <ModelStructure>\n";
  for (const auto& v : table)
    if (v.causality == Causality::output) o << "    <Output valueReference=\"" << v.vr << "\"" << run_dependencies(v, 0) << "/>\n";
  for (const auto& v : table)
    if (v.derivative_of >= 0)
      o << "    <ContinuousStateDerivative valueReference=\"" << v.vr << "\"" << derivative_dependencies(v, false, 0) << "/>\n";
  for (const auto& v : table) {
    if (v.causality == Causality::output)
      o << "    <InitialUnknown valueReference=\"" << v.vr << "\"" << initial_dependencies(v, 0) << "/>\n";
    if (v.derivative_of >= 0) o << "    <InitialUnknown valueReference=\"" << v.vr << "\"" << derivative_dependencies(v, true, 0) << "/>\n";
  }
  o << "  </ModelStructure>\n</fmiModelDescription>\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 || (std::string(argv[1]) != "2" && std::string(argv[1]) != "3")) {
    std::cerr << "usage: describe 2|3 OUTPUT.xml\n";
    return 2;
  }
  std::ofstream f(argv[2]);
  if (std::string(argv[1]) == "2") fmi2(f);
  else fmi3(f);
  return f ? 0 : 1;
}
