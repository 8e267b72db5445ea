#include "ancfit/problem/synthetic.hpp"

#include "ancfit/model/centreline.hpp"
#include "ancfit/general/errors.hpp"
#include "ancfit/general/format.hpp"
#include "ancfit/general/random.hpp"
#include "ancfit/model/mesh.hpp"
#include "ancfit/model/model.hpp"
#include "ancfit/case/parameters.hpp"
#include "ancfit/solvers/simulate.hpp"

namespace ancfit {

TankRun synthesize_run(const Case& c, double noise, unsigned seed, const std::vector<std::string>& overrides,
                       double spacing) {
  const SimulationResult result = simulate(c);
  const Mesh& mesh = result.model->mesh();
  // Depth of the deformed bottom end: markers only above it.
  const ElementVector last =
      result.coordinates.segment<kElementCoordinates>(Mesh::element_offset(mesh.num_elements() - 1));
  const double bottom_z = centreline_position(last, 1.0, mesh.element_length(mesh.num_elements() - 1)).z();
  SplitMix64 noise_draws(seed);
  TankRun run;
  run.set("synthetic", "true");
  run.set("case", c.source.string());
  run.set("name", c.name);
  run.set("rpm", format_exact(c.drive.rpm));
  run.set("current_speed", format_exact(c.environment.current_speed));
  run.set("length_in_air", format_exact(c.environment.length_in_air));
  run.set("noise", format_exact(noise));
  run.set("seed", std::to_string(seed));
  for (std::size_t i = 0; i < overrides.size(); ++i) run.set("set_" + std::to_string(i), overrides[i]);
  // The material constants of the case's law: a Hookean case has no c10, c01
  // (their fields, unused, are 0: recording them said the pipe had no stiffness).
  const bool hookean = c.material.model == MaterialModel::Hookean;
  for (const char* key : {"hydro.fy_scale", "damping.ratio", "bottom_reaction.nr_percent", "material.shear_modulus",
                          hookean ? "material.youngs_modulus" : "material.c10",
                          hookean ? "material.poisson_ratio" : "material.c01", "material.bulk_modulus"}) {
    try {
      run.set(std::string("true.") + key, format_exact(get_parameter(c, key)));
    } catch (const std::exception&) {
      // Not a parameter of this material law.
    }
  }
  const std::vector<double> depths = marker_depths(deepest_marker_depth(c, bottom_z), spacing);
  for (std::size_t k = 1; k <= depths.size(); ++k) {
    const double z = depths[k - 1];
    const DepthPoint point = locate_depth(result.coordinates, mesh, z);
    TankMarker marker;
    marker.z = z;
    marker.s = point.s;
    marker.x = point.position.x() + noise * noise_draws.standard_normal();
    marker.y = point.position.y() + noise * noise_draws.standard_normal();
    if (noise > 0.0) marker.sigma_x = noise, marker.sigma_y = noise;
    marker.id = "M" + std::to_string(k);
    run.markers.push_back(marker);
  }
  if (run.markers.empty())
    throw InputError(c.source.string() +
                     ": no marker below the waterline (the tank's markers are "
                     "every " +
                     format_number(spacing) +
                     " m of depth below it; environment.length_in_air = " + format_number(c.environment.length_in_air) +
                     " m of pipe.length = " + format_number(c.pipe.length) + " m)");
  return run;
}

}  // namespace ancfit
