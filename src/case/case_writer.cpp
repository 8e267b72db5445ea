// Writing a Case as a complete case file that parse_case() reads back to
// the same Case: every key of the schema in its order, the canonical
// material parameters, %.17g numbers.
#include <array>
#include <cstdio>
#include <sstream>
#include <string_view>

#include "ancfit/case/case_io.hpp"
#include "ancfit/case/schema.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/version.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (byte < 0x20 || byte == 0x7f) {
          std::array<char, 8> escape{};
          std::snprintf(escape.data(), escape.size(), "\\u%04x", byte);
          out += escape.data();
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

std::string toml_vec3(const Vec3& v) {
  return "[" + format_exact(v[0]) + ", " + format_exact(v[1]) + ", " + format_exact(v[2]) + "]";
}

std::string toml_value(const KeyValue& value) {
  struct Visitor {
    std::string operator()(double v) const { return format_exact(v); }
    std::string operator()(int v) const { return std::to_string(v); }
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(const std::string& v) const { return toml_string(v); }
    std::string operator()(const std::vector<std::array<double, 2>>& pairs) const {
      std::string out = "[";
      for (std::size_t i = 0; i < pairs.size(); ++i)
        out += (i ? ", [" : "[") + format_exact(pairs[i][0]) + ", " + format_exact(pairs[i][1]) + "]";
      return out + "]";
    }
    std::string operator()(const Vec3& v) const { return toml_vec3(v); }
  };
  return std::visit(Visitor{}, value);
}

class CaseWriter {
 public:
  explicit CaseWriter(const Case& c) : c_(c) {}

  std::string write() {
    out_ << "# ancfit " << kVersion << " case file: every key, as read back by `ancfit simulate`.\n";
    for (const CaseKey& key : case_schema()) {
      if (key.table == "load") {
        if (key.name == "kind") write_loads();
        continue;
      }
      if (key.table != table_) {
        table_ = key.table;
        out_ << "\n[" << table_ << "]\n";
      }
      if (key.handling == KeyHandling::ByHand) {
        write_by_hand(key);
      } else if (key.written && key.applies_to(c_) && (!key.write_if || key.write_if(c_))) {
        line(key.name, toml_value(key.get(c_)));
      }
    }
    return out_.str();
  }

 private:
  void line(std::string_view key, const std::string& value) { out_ << key << " = " << value << "\n"; }

  void write_by_hand(const CaseKey& key) {
    const std::string dotted = key.dotted();
    if (dotted == "damping.reference_frequency") {
      if (c_.damping.reference == ReferenceFrequency::Given)
        line(key.name, format_exact(c_.damping.reference_frequency));
      else
        line(key.name, toml_string(key.choices.at(static_cast<std::size_t>(c_.damping.reference))));
    } else if (dotted == "hydro.table") {
      line(key.name, toml_string(c_.hydro.table.empty() ? std::string() : fs::absolute(c_.hydro.table).string()));
    } else if (dotted == "mesh.elements") {
      line(key.name, c_.mesh.auto_elements ? toml_string("auto") : std::to_string(c_.mesh.elements));
    } else if (key.written) {
      throw std::logic_error("case writer: no writer for " + dotted);
    }
  }

  void write_loads() {
    for (const auto& load : c_.loads) {
      out_ << "\n[[load]]\n";
      if (load.kind == LoadKind::Distributed) {
        line("kind", toml_string("distributed"));
        line("force", toml_vec3(load.force));
        line("s_from", format_exact(load.s_from));
        line("s_to", format_exact(load.s_to));
      } else {
        line("kind", toml_string("point"));
        line("s", format_exact(load.s));
        line("force", toml_vec3(load.force));
        line("moment", toml_vec3(load.moment));
      }
    }
    table_ = "load";
  }

  const Case& c_;
  std::ostringstream out_;
  std::string table_;
};

}  // namespace

std::string case_to_toml(const Case& c) { return CaseWriter(c).write(); }

}  // namespace ancfit
