// Writing a Case as a complete case file that parse_case() reads back to
// the same Case: every key, the canonical material parameters, %.17g numbers.
#include <array>
#include <cstdio>
#include <sstream>
#include <string_view>

#include "ancfit/case/case_io.hpp"
#include "ancfit/version.hpp"

namespace ancfit {
namespace {

namespace fs = std::filesystem;

std::string toml_number(double value) {
  std::array<char, 40> buffer{};
  std::snprintf(buffer.data(), buffer.size(), "%.17g", value);
  return buffer.data();
}

std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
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
  std::string out(1, '[');
  out.append(toml_number(v[0])).append(", ").append(toml_number(v[1])).append(", ");
  return out.append(toml_number(v[2])).append(1, ']');
}

std::string toml_pairs(const std::vector<std::array<double, 2>>& pairs) {
  std::string out = "[";
  for (std::size_t i = 0; i < pairs.size(); ++i)
    out += (i ? ", [" : "[") + toml_number(pairs[i][0]) + ", " + toml_number(pairs[i][1]) + "]";
  return out + "]";
}

const char* reference_name(ReferenceFrequency reference) {
  switch (reference) {
    case ReferenceFrequency::ClampedClamped: return "clamped-clamped";
    case ReferenceFrequency::ClampedFree: return "clamped-free";
    case ReferenceFrequency::PinnedPinned: return "pinned-pinned";
    case ReferenceFrequency::Given: break;
  }
  return "";
}

const char* hydro_model_name(HydroModel model) {
  switch (model) {
    case HydroModel::None: return "none";
    case HydroModel::Crossflow: return "crossflow";
    case HydroModel::Table: return "table";
  }
  return "";
}

}  // namespace

std::string case_to_toml(const Case& c) {
  std::ostringstream out;
  const auto line = [&](std::string_view key, const std::string& value) {
    out << key << " = " << value << "\n";
  };
  const auto number = [&](std::string_view key, double value) { line(key, toml_number(value)); };
  const auto integer = [&](std::string_view key, int value) { line(key, std::to_string(value)); };
  const auto word = [&](std::string_view key, std::string_view value) {
    line(key, toml_string(value));
  };
  const auto boolean = [&](std::string_view key, bool value) {
    line(key, value ? "true" : "false");
  };

  out << "# ancfit " << kVersion << " case file: every key, as read back by `ancfit simulate`.\n";
  word("name", c.name);

  out << "\n[pipe]\n";
  number("length", c.pipe.length);
  number("outer_diameter", c.pipe.outer_diameter);
  number("inner_diameter", c.pipe.inner_diameter);
  number("density", c.pipe.density);
  boolean("flooded", c.pipe.flooded);

  out << "\n[material]\n";
  word("model", to_string(c.material.model));
  if (c.material.model == MaterialModel::Hookean) {
    number("youngs_modulus", c.material.youngs_modulus);
    number("poisson_ratio", c.material.poisson_ratio);
  } else {
    number("c10", c.material.c10);
    if (c.material.model == MaterialModel::MooneyRivlin) number("c01", c.material.c01);
    number("bulk_modulus", c.material.bulk_modulus);
  }
  boolean("locking_cure", c.material.locking_cure);

  out << "\n[damping]\n";
  number("ratio", c.damping.ratio);
  if (c.damping.reference == ReferenceFrequency::Given)
    number("reference_frequency", c.damping.reference_frequency);
  else
    word("reference_frequency", reference_name(c.damping.reference));
  word("split", c.damping.split == DampingSplit::Uniform ? "uniform" : "htun2020");

  out << "\n[environment]\n";
  number("gravity", c.environment.gravity);
  number("water_density", c.environment.water_density);
  number("current_speed", c.environment.current_speed);
  number("length_in_air", c.environment.length_in_air);

  out << "\n[drive]\n";
  number("rpm", c.drive.rpm);

  out << "\n[boundary]\n";
  word("top", to_string(c.boundary.top));
  word("bottom", to_string(c.boundary.bottom));

  out << "\n[bottom_reaction]\n";
  number("nr_percent", c.bottom_reaction.nr_percent);
  word("basis", c.bottom_reaction.basis == WeightBasis::DryWeight ? "dry-weight"
                                                                   : "submerged-weight");

  out << "\n[hydro]\n";
  word("model", hydro_model_name(c.hydro.model));
  number("fx_scale", c.hydro.fx_scale);
  number("fy_scale", c.hydro.fy_scale);
  number("fz_scale", c.hydro.fz_scale);
  number("added_mass_coefficient", c.hydro.added_mass_coefficient);
  line("drag", toml_pairs(c.hydro.drag));
  line("lift", toml_pairs(c.hydro.lift));
  number("tangential_drag", c.hydro.tangential_drag);
  word("table", c.hydro.table.empty() ? std::string() : fs::absolute(c.hydro.table).string());
  number("table_reference_speed", c.hydro.table_reference_speed);
  word("table_interpolation", c.hydro.table_interpolation == TableInterpolation::Polynomial
                                  ? "polynomial"
                                  : "bilinear");
  integer("table_degree", c.hydro.table_degree);

  for (const auto& load : c.loads) {
    out << "\n[[load]]\n";
    if (load.kind == LoadKind::Distributed) {
      word("kind", "distributed");
      line("force", toml_vec3(load.force));
      number("s_from", load.s_from);
      number("s_to", load.s_to);
    } else {
      word("kind", "point");
      number("s", load.s);
      line("force", toml_vec3(load.force));
      line("moment", toml_vec3(load.moment));
    }
  }

  out << "\n[mesh]\n";
  if (c.mesh.auto_elements)
    word("elements", "auto");
  else
    integer("elements", c.mesh.elements);
  if (c.mesh.tolerance > 0.0) number("tolerance", c.mesh.tolerance);
  number("grading", c.mesh.grading);
  word("element", to_string(c.mesh.element));
  integer("axial_points", c.mesh.axial_points);
  integer("radial_points", c.mesh.radial_points);
  integer("angular_points", c.mesh.angular_points);

  out << "\n[solver]\n";
  word("method", c.solver.method == SolverMethod::Steady ? "steady" : "transient");
  integer("max_iterations", c.solver.max_iterations);
  number("tolerance", c.solver.tolerance);
  integer("max_load_steps", c.solver.max_load_steps);

  out << "\n[transient]\n";
  number("time_step", c.transient.time_step);
  number("end_time", c.transient.end_time);
  number("ramp_time", c.transient.ramp_time);
  number("spectral_radius", c.transient.spectral_radius);
  number("steady_tolerance", c.transient.steady_tolerance);
  integer("average_revolutions", c.transient.average_revolutions);
  return out.str();
}

}  // namespace ancfit
