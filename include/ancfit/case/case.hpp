// A validated case: every input of one forward solve, in SI units.
//
// A Case is produced only by read_case() (case_io.hpp) or by code that fills
// it and calls validate(); the model never re-checks it.  rpm and degrees are
// converted at the file boundary, so `drive.omega` is rad/s here.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ancfit/fem/element_formulation.hpp"
#include "ancfit/fem/material_model.hpp"

namespace ancfit {

using Vec3 = std::array<double, 3>;

struct PipeSpec {
  double length = 3.155;            // m
  double outer_diameter = 0.01905;  // m
  double inner_diameter = 0.01588;  // m (0 for a solid rod)
  double density = 2160.0;          // kg/m^3
  bool flooded = true;              // bore water below the waterline is carried
};

struct MaterialSpec {
  MaterialModel model = MaterialModel::Hookean;
  // Hookean: youngs_modulus, poisson_ratio.  Hyperelastic laws: c10, c01,
  // bulk_modulus (a file may give youngs_modulus + poisson_ratio
  // [+ c01_fraction] instead; read_case converts).
  double youngs_modulus = 0.640e9;
  double poisson_ratio = 0.46;
  double c10 = 0.0;
  double c01 = 0.0;
  double bulk_modulus = 0.0;
  // Locking cure (docs/locking.md).  false reproduces the locked element.
  bool locking_cure = true;
};

enum class ReferenceFrequency { ClampedClamped, ClampedFree, PinnedPinned, Given };
enum class DampingSplit { Uniform, Htun2020 };

struct DampingSpec {
  double ratio = 0.0;  // xi
  ReferenceFrequency reference = ReferenceFrequency::ClampedClamped;
  double reference_frequency = 0.0;  // rad/s, when reference == Given
  DampingSplit split = DampingSplit::Uniform;
};

struct EnvironmentSpec {
  double gravity = 9.81;          // m/s^2 along +z (down)
  double water_density = 1000.0;  // kg/m^3
  double current_speed = 0.0;     // m/s along +x
  double length_in_air = 0.0;     // m of pipe above the waterline
};

struct DriveSpec {
  double rpm = 0.0;      // about +z, as read
  double omega() const;  // rad/s
};

enum class EndCondition { Clamped, Pinned, Guided, Free };

struct BoundarySpec {
  EndCondition top = EndCondition::Clamped;
  EndCondition bottom = EndCondition::Guided;
};

enum class WeightBasis { DryWeight, SubmergedWeight };

struct BottomReactionSpec {
  double nr_percent = 0.0;
  WeightBasis basis = WeightBasis::DryWeight;
};

enum class HydroModel { None, Crossflow, Table };
enum class TableInterpolation { Polynomial, Bilinear };

struct HydroSpec {
  HydroModel model = HydroModel::None;
  double fx_scale = 1.0, fy_scale = 1.0, fz_scale = 1.0;
  double added_mass_coefficient = 1.0;
  // (spin ratio a, coefficient) pairs, a increasing.  Nominal defaults.
  std::vector<std::array<double, 2>> drag = {{0.0, 1.0}, {10.0, 1.0}};
  std::vector<std::array<double, 2>> lift = {{0.0, 0.0}, {3.0, 3.0}, {10.0, 3.0}};
  double tangential_drag = 0.0;
  // model = "table"
  std::filesystem::path table;         // absolute after read_case
  double table_reference_speed = 0.3;  // m/s at which the table was computed
  TableInterpolation table_interpolation = TableInterpolation::Polynomial;
  int table_degree = 3;
};

enum class LoadKind { Distributed, Point };

struct LoadSpec {
  LoadKind kind = LoadKind::Distributed;
  Vec3 force{0.0, 0.0, 0.0};        // N/m (distributed) or N (point)
  Vec3 moment{0.0, 0.0, 0.0};       // N m (point only)
  double s_from = 0.0, s_to = 0.0;  // distributed
  double s = 0.0;                   // point
};

struct MeshSpec {
  int elements = 30;
  // mesh.elements = "auto": the smallest mesh of the sequence 6, 8, 12, 16,
  // 24, ... whose estimated discretization error (solvers/mesh_error.hpp) is
  // under `tolerance`; `elements` is then the mesh chosen.
  bool auto_elements = false;
  // The mesh-error tolerance: in simulate a fraction of the peak lateral
  // deflection (default 1e-4), in a fit units of the data's sigma (default
  // 0.1).  0: the default of the context.
  double tolerance = 0.0;
  // Ratio of the longest (middle) element to the two end ones, the lengths
  // growing geometrically from each end (bending boundary layers at the top
  // and at the bottom support); 1 = equal elements.
  double grading = 1.0;
  ElementFormulation element = ElementFormulation::ElasticLine;
  int axial_points = 5;    // Gauss points along each element
  int radial_points = 2;   // Gauss-Legendre in r (weight r dr)
  int angular_points = 8;  // evenly spaced angles
};

enum class SolverMethod { Steady, Transient };

struct TransientSpec {
  double time_step = 2e-3;         // s
  double end_time = 30.0;          // s, hard stop
  double ramp_time = 2.0;          // s, rpm and current ramp from 0 (0 = step)
  double spectral_radius = 0.8;    // generalized-alpha rho_infinity, [0, 1]
  double steady_tolerance = 1e-4;  // profile change over one revolution / peak
  int average_revolutions = 2;     // revolutions averaged for the output profile
};

// How the steady solver updates the coordinates (docs/model-notes.md,
// "Turning Newton updates").
enum class NewtonUpdate {
  Turning,  // nodal frames and element chords turned exactly, <= 0.5 rad a step; idle stages skipped
  Linear,   // e += step, every stage on the path (the solver before the turning update)
};

// How the steady solver follows the internal-damping stage of its path
// (docs/model-notes.md, "The damping path by pseudo-arclength").
enum class DampingPath {
  Arclength,  // pseudo-arclength through turning points, from the undamped state
  Natural,    // damping-factor steps (the solver before 2026-12-15): stops at a fold
};

struct SolverSpec {
  SolverMethod method = SolverMethod::Steady;
  int max_iterations = 30;   // Newton iterations per load step
  double tolerance = 1e-10;  // relative residual
  int max_load_steps = 64;   // continuation steps before giving up
  NewtonUpdate newton_update = NewtonUpdate::Turning;
  DampingPath damping_path = DampingPath::Arclength;
  int max_path_points = 1000;  // arclength points of the damping stage before giving up
};

struct Case {
  std::string name = "case";
  std::filesystem::path source;  // the file it was read from ("" if built)
  PipeSpec pipe;
  MaterialSpec material;
  DampingSpec damping;
  EnvironmentSpec environment;
  DriveSpec drive;
  BoundarySpec boundary;
  BottomReactionSpec bottom_reaction;
  HydroSpec hydro;
  std::vector<LoadSpec> loads;
  MeshSpec mesh;
  SolverSpec solver;
  TransientSpec transient;
};

// Names as they appear in case files (for summaries and errors).
const char* to_string(MaterialModel);
const char* to_string(EndCondition);
const char* to_string(ElementFormulation);

// youngs_modulus and poisson_ratio of a hyperelastic law set to its
// small-strain values from c10 + c01 and bulk_modulus (a Hookean law is left
// alone).  Every path that changes those constants calls this, so a written
// and re-read case is bit-identical.
void fill_small_strain_moduli(MaterialSpec& material);

// The constants the law is written in, in this order (the arguments of
// homogeneous_stress):
//   neo-hookean, mooney-rivlin: c10, c01, bulk_modulus (Pa; neo-hookean
//     ignores c01, as make_material does, and its derivative is 0);
//   hookean: youngs_modulus (Pa), poisson_ratio, 0 (unused).
std::array<double, 3> law_constants(const MaterialSpec& material);
// Writes them back (the inverse of law_constants; derived moduli refreshed).
void set_law_constants(MaterialSpec& material, const std::array<double, 3>& constants);

}  // namespace ancfit
