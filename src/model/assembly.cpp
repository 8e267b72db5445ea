#include "ancfit/model/assembly.hpp"

#include <algorithm>
#include <exception>
#include <thread>
#include <vector>

#include "ancfit/general/parallel.hpp"

namespace ancfit {
namespace {

// Meshes from this size compute their elements on all cores by default;
// below it the threads cost more than they save (and fits already run their
// cases in parallel).
constexpr int kParallelElements = 256;

// Static initialization runs on the main thread.
const std::thread::id kMainThread = std::this_thread::get_id();

// Threads for one assembly.  By default (requested <= 0) only a solve on the
// main thread spreads its elements: the fit's and the sensitivity study's
// pools already keep the cores busy.
int threads_for(int requested, int elements) {
  if (requested > 0) return std::min(requested, elements);
  if (elements < kParallelElements || std::this_thread::get_id() != kMainThread) return 1;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Calls compute(element, force, stiffness) for every element, on `cores`
// threads, and adds the results with add() in element order, so the sums are
// bitwise the same however many threads computed them.
template <class Compute, class Scatter>
void for_each_element(int elements, int cores, bool jacobians, Compute compute, Scatter add) {
  if (cores < 2) {
    ElementVector force;
    ElementMatrix stiffness;
    for (int element = 0; element < elements; ++element) {
      compute(element, force, stiffness);
      add(element, force, stiffness);
    }
    return;
  }
  std::vector<ElementVector> forces(static_cast<std::size_t>(elements));
  // Without Jacobians compute() does not touch its stiffness: one shared dummy.
  std::vector<ElementMatrix> stiffnesses(jacobians ? static_cast<std::size_t>(elements) : 1);
  // One contiguous chunk of elements per thread; an exception in a worker
  // (bad_alloc) is carried to the caller, as on one thread.
  const int chunk = (elements + cores - 1) / cores;
  parallel_for(cores, cores, [&](int, int t) {
    for (int element = t * chunk; element < std::min(elements, (t + 1) * chunk); ++element)
      compute(element, forces[element], stiffnesses[jacobians ? element : 0]);
  });
  for (int element = 0; element < elements; ++element)
    add(element, forces[element], stiffnesses[jacobians ? element : 0]);
}

// The spin operator G of model.hpp turns each node's section gradients,
// r_y -> r_z and r_z -> -r_y: A G is a signed swap of A's columns, and G^2
// is -1 on those columns and 0 elsewhere.  Dense products would cost three
// 24^3 multiplications per element, more than its internal forces.
void add_times_spin(const ElementMatrix& a, double scale, ElementMatrix& out) {
  for (int node = 0; node < 2; ++node) {
    const int ry = node * kCoordinatesPerNode + 6, rz = ry + 3;
    out.middleCols<3>(rz) += scale * a.middleCols<3>(ry);
    out.middleCols<3>(ry) -= scale * a.middleCols<3>(rz);
  }
}
ElementVector times_spin(const ElementVector& e) {
  ElementVector out = ElementVector::Zero();
  for (int node = 0; node < 2; ++node) {
    const int ry = node * kCoordinatesPerNode + 6, rz = ry + 3;
    out.segment<3>(ry) = e.segment<3>(rz);
    out.segment<3>(rz) = -e.segment<3>(ry);
  }
  return out;
}
// out += scale m (x) I_3 G^2: -scale m(k, l) on the section-gradient columns.
void add_mass_times_spin_squared(const MassBlocks& m, double scale, ElementMatrix& out) {
  for (int l : {2, 3, 6, 7})
    for (int k = 0; k < kElementBlocks; ++k) out.block<3, 3>(3 * k, 3 * l).diagonal().array() -= scale * m(k, l);
}

}  // namespace

Assembler::Assembler(const Model& model, bool jacobians, int threads) : model_(model), requested_threads_(threads) {
  if (!jacobians) return;
  // The pattern is built directly in compressed columns: a coordinate's
  // column holds the rows of every element that contains it, one contiguous
  // range of coordinates (those elements all overlap at it); free indices
  // follow the coordinates' order (boundary.cpp).  Triplets and their sort
  // cost about a tenth of a cold tank solve.
  const Constraints& constraints = model.constraints();
  const int elements = model.mesh().num_elements();
  const int coordinates = static_cast<int>(Mesh::element_offset(elements)) + kCoordinatesPerNode;
  std::vector<int> first_row(static_cast<std::size_t>(coordinates), coordinates);
  std::vector<int> end_row(static_cast<std::size_t>(coordinates), 0);
  for (int element = 0; element < elements; ++element) {
    const int offset = static_cast<int>(Mesh::element_offset(element));
    for (int k = 0; k < kElementCoordinates; ++k) {
      first_row[offset + k] = std::min(first_row[offset + k], offset);
      end_row[offset + k] = std::max(end_row[offset + k], offset + kElementCoordinates);
    }
  }
  // free_before[i]: free coordinates among 0 .. i-1.
  std::vector<int> free_before(static_cast<std::size_t>(coordinates) + 1, 0);
  for (int i = 0; i < coordinates; ++i) free_before[i + 1] = free_before[i] + (constraints.free_index(i) >= 0 ? 1 : 0);
  const int n_free = constraints.num_free();
  pattern_.resize(n_free, n_free);
  std::vector<int> outer(static_cast<std::size_t>(n_free) + 1, 0);
  for (int col = 0; col < n_free; ++col) {
    const int c = constraints.free_to_full()[col];
    outer[col + 1] = outer[col] + free_before[end_row[c]] - free_before[first_row[c]];
  }
  pattern_.resizeNonZeros(outer[n_free]);
  std::copy(outer.begin(), outer.end(), pattern_.outerIndexPtr());
  int* inner = pattern_.innerIndexPtr();
  for (int col = 0; col < n_free; ++col) {
    const int c = constraints.free_to_full()[col];
    for (int k = outer[col], row = free_before[first_row[c]]; k < outer[col + 1]; ++k, ++row) inner[k] = row;
  }
  std::fill(pattern_.valuePtr(), pattern_.valuePtr() + pattern_.nonZeros(), 0.0);

  // Where each element entry lands in the compressed value array.
  scatter_.assign(static_cast<std::size_t>(elements) * kElementCoordinates * kElementCoordinates, -1);
  for (int element = 0; element < elements; ++element) {
    const int offset = static_cast<int>(Mesh::element_offset(element));
    for (int b = 0; b < kElementCoordinates; ++b) {
      const int col = constraints.free_index(offset + b);
      if (col < 0) continue;
      const int column_start = outer[col] - free_before[first_row[offset + b]];
      for (int a = 0; a < kElementCoordinates; ++a) {
        const int row = constraints.free_index(offset + a);
        if (row < 0) continue;
        scatter_[(static_cast<std::size_t>(element) * kElementCoordinates + b) * kElementCoordinates + a] =
            column_start + row;
      }
    }
  }
}

void Assembler::scatter(int element, const ElementMatrix& block, Eigen::SparseMatrix<double>& target) const {
  double* values = target.valuePtr();
  const int* map = scatter_.data() + static_cast<std::size_t>(element) * kElementCoordinates * kElementCoordinates;
  const double* source = block.data();  // column-major, as the map
  for (int i = 0; i < kElementCoordinates * kElementCoordinates; ++i)
    if (map[i] >= 0) values[map[i]] += source[i];
}

void Assembler::prepare(Eigen::VectorXd& residual, Eigen::SparseMatrix<double>* jacobian, Eigen::Index size) const {
  residual.setZero(size);
  if (jacobian) {
    if (jacobian->nonZeros() != pattern_.nonZeros()) *jacobian = pattern_;
    std::fill(jacobian->valuePtr(), jacobian->valuePtr() + jacobian->nonZeros(), 0.0);
  }
}

void Assembler::element_force(int element, const ElementVector& e, const ElementVector* edot, double factor,
                              ElementVector& force, ElementMatrix* stiffness, ElementMatrix* damping) const {
  force.setZero();
  if (stiffness) stiffness->setZero();
  if (damping) damping->setZero();
  model_.internal_forces(element).add(e, edot, force, stiffness, damping);
  // The hydrodynamic force is external: F = Q_int - factor Q_hydro (linear
  // in the factor, so added with -factor in place).
  model_.hydro_loads().add_force(element, e, edot, -factor, force, stiffness, damping);
}

void Assembler::add_global_loads(const Eigen::VectorXd& e, double factor, double jacobian_scale,
                                 Eigen::VectorXd& residual, Eigen::SparseMatrix<double>* jacobian) const {
  residual.noalias() -= factor * model_.loads().constant_force();
  Eigen::VectorXd external = Eigen::VectorXd::Zero(e.size());
  const ElementJacobianSink sink = [&](int element, const ElementMatrix& block) {
    scatter(element, -jacobian_scale * block, *jacobian);
  };
  model_.loads().add_configuration_dependent(e, factor, external, jacobian ? &sink : nullptr);
  residual -= external;
}

ElementMatrix Assembler::element_mass(int element, const ElementVector& e) const {
  ElementMatrix m = expand_blocks(model_.element_mass(element));
  model_.hydro_loads().add_added_mass(element, e, m);
  return m;
}

void Assembler::steady(const Eigen::VectorXd& e, const LoadLevel& level, Eigen::VectorXd& residual,
                       Eigen::SparseMatrix<double>* jacobian) const {
  const Mesh& mesh = model_.mesh();
  const double omega = level.spin * model_.omega();
  const bool spinning = omega != 0.0;
  prepare(residual, jacobian, e.size());
  const auto compute = [&](int element, ElementVector& force, ElementMatrix& stiffness) {
    const ElementVector element_e = e.segment<kElementCoordinates>(Mesh::element_offset(element));
    ElementVector spin_rate;
    ElementMatrix damping;
    // The material rate seen by the viscous law; the hydrodynamic force sees
    // only positional velocities, which are zero here.
    if (spinning) spin_rate = (level.damping * omega) * times_spin(element_e);
    element_force(element, element_e, spinning ? &spin_rate : nullptr, level.flow, force,
                  jacobian ? &stiffness : nullptr, jacobian && spinning ? &damping : nullptr);
    if (spinning) {
      // omega^2 M G^2 e: the section's centripetal inertia (structural mass;
      // the water's added mass acts on the centreline, which is at rest).
      const MassBlocks& m = model_.element_mass(element);
      const ElementVector g2e = times_spin(times_spin(element_e));
      const NodalMatrix inertia = omega * omega * nodal_matrix(g2e) * m;
      force += Eigen::Map<const ElementVector>(inertia.data());
      if (jacobian) {
        add_times_spin(damping, level.damping * omega, stiffness);
        add_mass_times_spin_squared(m, omega * omega, stiffness);
      }
    }
  };
  const auto add = [&](int element, const ElementVector& force, const ElementMatrix& stiffness) {
    residual.segment<kElementCoordinates>(Mesh::element_offset(element)) += force;
    if (jacobian) scatter(element, stiffness, *jacobian);
  };
  for_each_element(mesh.num_elements(), threads_for(requested_threads_, mesh.num_elements()), jacobian != nullptr,
                   compute, add);
  add_global_loads(e, level.loads, 1.0, residual, jacobian);
}

void Assembler::transient(const Eigen::VectorXd& e, const Eigen::VectorXd& edot, const Eigen::VectorXd& eddot,
                          double factor, double c_velocity, double c_position, Eigen::VectorXd& residual,
                          Eigen::SparseMatrix<double>* jacobian) const {
  const Mesh& mesh = model_.mesh();
  prepare(residual, jacobian, e.size());
  const auto compute = [&](int element, ElementVector& force, ElementMatrix& stiffness) {
    const Eigen::Index offset = Mesh::element_offset(element);
    const ElementVector element_e = e.segment<kElementCoordinates>(offset);
    const ElementVector element_edot = edot.segment<kElementCoordinates>(offset);
    ElementMatrix damping;
    element_force(element, element_e, &element_edot, factor, force, jacobian ? &stiffness : nullptr,
                  jacobian ? &damping : nullptr);
    // The added mass depends on the tangent; its derivative is left out of
    // the iteration matrix (a modified Newton term, small beside K).
    const ElementMatrix mass = element_mass(element, element_e);
    force.noalias() += mass * eddot.segment<kElementCoordinates>(offset);
    if (jacobian) {
      stiffness *= c_position;
      stiffness.noalias() += c_velocity * damping + mass;
    }
  };
  const auto add = [&](int element, const ElementVector& force, const ElementMatrix& stiffness) {
    residual.segment<kElementCoordinates>(Mesh::element_offset(element)) += force;
    if (jacobian) scatter(element, stiffness, *jacobian);
  };
  for_each_element(mesh.num_elements(), threads_for(requested_threads_, mesh.num_elements()), jacobian != nullptr,
                   compute, add);
  add_global_loads(e, factor, c_position, residual, jacobian);
}

void Assembler::mass(const Eigen::VectorXd& e, Eigen::SparseMatrix<double>& mass) const {
  if (mass.nonZeros() != pattern_.nonZeros()) mass = pattern_;
  std::fill(mass.valuePtr(), mass.valuePtr() + mass.nonZeros(), 0.0);
  for (int element = 0; element < model_.mesh().num_elements(); ++element)
    scatter(element, element_mass(element, e.segment<kElementCoordinates>(Mesh::element_offset(element))), mass);
}

}  // namespace ancfit
