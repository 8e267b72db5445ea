#include "ancfit/fem/internal_forces.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ancfit/fem/quadrature.hpp"

namespace ancfit {
namespace {

// Every strain component of both formulations is a quadratic form of the
// nodal vectors e_k (docs/element.md):  E_i = 1/2 <G_i, C> - offset_i, with
// C_kl = e_k . e_l the element's 8x8 Gram matrix and G_i symmetric and
// constant.  Then dE_i/de_k = sum_l G_i,kl e_l (the 3x8 matrix E G_i), the
// second derivative is G_i (x) I_3, and the force sum_i S_i dE_i/de is
// E G_s with G_s = sum_i S_i G_i: one 8x8 matrix gives the force and the
// geometric stiffness.  Across the section a component is a polynomial in
// (y, z): G_i = sum_m phi_m(y, z) G_i,m over the monomials below.

using Block = Eigen::Matrix<double, kElementBlocks, kElementBlocks>;
using Shape = Eigen::Matrix<double, kElementBlocks, 1>;
using Row = Eigen::Matrix<double, 1, kElementCoordinates>;

// Voigt components (material.hpp): xx, yy, zz, yz, xz, xy (engineering shear).
constexpr int kXX = 0, kYY = 1, kZZ = 2, kYZ = 3, kXZ = 4, kXY = 5;
// Section monomials phi_m: 1, y, z, y^2, y z, z^2.
constexpr int kMonomials = 6;
constexpr int kOne = 0, kY = 1, kZ = 2, kYSquared = 3, kYZProduct = 4, kZSquared = 5;
using Monomials = std::array<double, kMonomials>;
// The 3-point Gauss-Legendre abscissae on [0, 1].
const std::array<double, 3> kAxialTyingPoints = {0.5 - 0.5 * std::sqrt(0.6), 0.5, 0.5 + 0.5 * std::sqrt(0.6)};
Monomials monomials(double y, double z) { return {1.0, y, z, y * y, y * z, z * z}; }

// Nodal blocks: r1, r1_x, r1_y, r1_z, r2, r2_x, r2_y, r2_z.
constexpr int kX1 = 1, kY1 = 2, kZ1 = 3, kX2 = 5, kY2 = 6, kZ2 = 7;

// (E u) . (E v) = 1/2 <sym(u, v), C>.
Block sym(const Shape& u, const Shape& v) { return u * v.transpose() + v * u.transpose(); }
Block square(const Shape& u) { return u * u.transpose(); }
Shape unit(int block) { return Shape::Unit(block); }

}  // namespace

// One strain component at one axial station: its terms G_i,m.
struct ElementInternalForces::Component {
  struct Entry {
    int row, col;
    double value;
  };
  std::array<int, kMonomials> monomial{};
  std::array<Block, kMonomials> g;
  // The nonzeros of each g (a few of its 64: the terms are products of
  // sparse shape vectors), for the centreline's terms evaluated per call.
  std::array<std::vector<Entry>, kMonomials> entries;
  int count = 0;
  double offset = 0.0;
  void index_entries() {
    for (int t = 0; t < count; ++t) {
      entries[t].clear();
      for (int col = 0; col < kElementBlocks; ++col)
        for (int row = 0; row < kElementBlocks; ++row)
          if (g[t](row, col) != 0.0) entries[t].push_back({row, col, g[t](row, col)});
    }
  }
  void add(int m, const Block& term) {
    for (int t = 0; t < count; ++t)
      if (monomial[t] == m) {
        g[t] += term;
        return;
      }
    monomial[count] = m;
    g[count++] = term;
  }
};

// Of one beam component (xx, xz, xy) at one station: the section sums
// M_tu = sum_q w_station w_q phi_t(q) phi_u(q) over its monomials t, u.  A
// linear law's section sum of b^T D b is then D sum_tu M_tu grad_t grad_u^T.
struct ElementInternalForces::BeamMoments {
  Eigen::Matrix<double, kMonomials, kMonomials> moment = Eigen::Matrix<double, kMonomials, kMonomials>::Zero();
};

// The parts of the element's forces that are quadratic forms of the nodal
// matrix N with constant coefficients, as constant tensors (docs/element.md,
// "The constant tensors").  Every strain term's gradient is N G, so the
// linear beam law's stiffness is
//   K[(i,a),(j,b)] = sum_pq N_ip N_jq T[(p,a),(q,b)],
//   T = sum_stations sum_components modulus sum_tu M_tu G_t (x) G_u,
// and its stress matrix T : (C - C_0)/2.  The viscous tensor holds the beam part's
// viscous law and the centreline's (its viscous matrix is constant too):
// damping N T_v N, stiffness N T_v Ndot, stress T_v : sym(N^T Ndot).  The
// first node's position block is left out: N's column 0 is zero
// (`relative`), and every G has G[., 0] = -G[., 4] (translation), so p, a,
// q, b run over blocks 1..7 and block 0 is filled from block 4.
struct ElementInternalForces::BeamTensor {
  static constexpr int kBlocks = kElementBlocks - 1;  // 7
  static constexpr int kSize = kBlocks * kBlocks;     // 49: p' + 7 a'
  // T[(p,a),(q,b)] at row b' + 7 p' + 49 a', column q', stored by rows as
  // the nonzeros of the two tensors' common pattern (641 of 2401 for the
  // elastic line: the section's odd moments vanish).
  static constexpr int kRows = kSize * kBlocks;  // 343
  std::array<int, kRows + 1> row_start{};
  std::vector<int> column;
  std::vector<double> elastic, viscous;
  // The Gram matrix of the straight reference element (unit gradients): a
  // term's constant is 1/2 <G, C_0>, so the beam stress is T : (C - C_0)/2,
  // the difference taken before the sum (T : C/2 less a constant would
  // cancel E A-sized sums to the strain, 1e-5 on the tank pipe).
  Block reference_gram = Block::Zero();
};

struct ElementInternalForces::Station {
  double weight;  // axial Gauss weight times the element length, m
  std::array<Component, 6> component;
  std::array<BeamMoments, 3> beam;  // of kBeamComponents
};

struct ElementInternalForces::SectionPoint {
  Monomials phi;
  double weight;  // m^2
};

namespace {

using Component = ElementInternalForces::Component;
using Station = ElementInternalForces::Station;

// Coefficients of r_x on the centreline at xi (cubic Hermite).
Shape centreline_tangent(double at, double length) {
  Shape rx;
  rx << (6.0 * at * at - 6.0 * at) / length, 1.0 - 4.0 * at + 3.0 * at * at, 0.0, 0.0,
      (6.0 * at - 6.0 * at * at) / length, 3.0 * at * at - 2.0 * at, 0.0, 0.0;
  return rx;
}

// Gradient coefficients of one station: r_y, r_z on the centreline and r_y,x, r_z,x.
struct SectionShapes {
  Shape ry = Shape::Zero(), rz = Shape::Zero(), ry_x = Shape::Zero(), rz_x = Shape::Zero();
};

// The thesis' element: D = [r_x + y r_y,x + z r_z,x, r_y, r_z] everywhere.
void add_continuum_strain(std::array<Component, 6>& c, const Shape& rx, const SectionShapes& g) {
  c[kXX].add(kOne, square(rx));
  c[kXX].add(kY, sym(rx, g.ry_x));
  c[kXX].add(kZ, sym(rx, g.rz_x));
  c[kYY].add(kOne, square(g.ry));
  c[kZZ].add(kOne, square(g.rz));
  c[kYZ].add(kOne, sym(g.ry, g.rz));
  c[kXZ].add(kOne, sym(rx, g.rz));
  c[kXZ].add(kY, sym(g.ry_x, g.rz));
  c[kXZ].add(kZ, sym(g.rz_x, g.rz));
  c[kXY].add(kOne, sym(rx, g.ry));
  c[kXY].add(kY, sym(g.ry_x, g.ry));
  c[kXY].add(kZ, sym(g.rz_x, g.ry));
}

// Elastic line.  Bending: the fibre stretch y r_x . r_y,x becomes
// -y r_xx . r_y (the same where r_x . r_y = 0), with r_xx from the cubic
// centreline: a curvature linear along the element, as in a cubic Hermite
// beam (exact for the linear rows of docs/element.md).  Of a uniformly bent
// element (turn phi), the pointwise product with the interpolated r_y is
// short by phi^2/12 on average (r_y shortens between the nodes) and the
// product tied at the nodes, where r_y has its true length, long by
// phi^2/12; their mean is exact to O(phi^4) (docs/element.md derives it).
void add_elastic_line_strain(std::array<Component, 6>& c, double xi, double length, const SectionShapes& g) {
  Shape rxx0, rxx1;  // r_xx at xi = 0 and at xi = 1
  const double l2 = length * length;
  rxx0 << -6.0 / l2, -4.0 / length, 0.0, 0.0, 6.0 / l2, -2.0 / length, 0.0, 0.0;
  rxx1 << 6.0 / l2, 2.0 / length, 0.0, 0.0, -6.0 / l2, 4.0 / length, 0.0, 0.0;
  const Shape rxx = (1.0 - xi) * rxx0 + xi * rxx1;
  auto tied = [xi](const Block& node1, const Block& node2) -> Block { return (1.0 - xi) * node1 + xi * node2; };
  // Axial strain of the centreline: (|r_x|^2 - 1)/2 interpolated through the
  // three Gauss points (quadratic), the space of u' of a cubic centreline.
  // Pointwise, the quartic part of w'^2/2 in a bent element has no axial
  // displacement to balance it (membrane locking: -0.29 % vs -0.18 % on the
  // tank case at 12 elements); two points leave an axial mode free and move
  // the mesh limit (docs/element.md).
  for (const auto& tying : kAxialTyingPoints) {
    double lagrange = 1.0;
    for (const double other : kAxialTyingPoints)
      if (other != tying) lagrange *= (xi - other) / (tying - other);
    c[kXX].add(kOne, lagrange * square(centreline_tangent(tying, length)));
  }
  c[kXX].add(kY, -0.5 * (tied(sym(rxx0, unit(kY1)), sym(rxx1, unit(kY2))) + sym(rxx, g.ry)));
  c[kXX].add(kZ, -0.5 * (tied(sym(rxx0, unit(kZ1)), sym(rxx1, unit(kZ2))) + sym(rxx, g.rz)));
  // Transverse and shear strains of the centreline tied at the nodes: a
  // linearly interpolated r_y shortens between the nodes when the section
  // turns (curvature-thickness locking), and r_x . r_y cannot vanish inside
  // an element with a cubic centreline and a linear r_y (shear locking).
  c[kYY].add(kOne, tied(square(unit(kY1)), square(unit(kY2))));
  c[kZZ].add(kOne, tied(square(unit(kZ1)), square(unit(kZ2))));
  c[kYZ].add(kOne, tied(sym(unit(kY1), unit(kZ1)), sym(unit(kY2), unit(kZ2))));
  c[kXZ].add(kOne, tied(sym(unit(kX1), unit(kZ1)), sym(unit(kX2), unit(kZ2))));
  c[kXY].add(kOne, tied(sym(unit(kX1), unit(kY1)), sym(unit(kX2), unit(kY2))));
  // Torsion as in the continuum element; y r_y,x . r_y = y d/dx |r_y|^2 / 2
  // (and z r_z,x . r_z) from the nodal lengths.
  c[kXZ].add(kY, sym(g.ry_x, g.rz));
  c[kXZ].add(kZ, (square(unit(kZ2)) - square(unit(kZ1))) / length);
  c[kXY].add(kY, (square(unit(kY2)) - square(unit(kY1))) / length);
  c[kXY].add(kZ, sym(g.rz_x, g.ry));
}

// The strain polynomial of one axial station xi (docs/element.md).
std::array<Component, 6> station_strain(ElementFormulation formulation, double xi, double length) {
  SectionShapes g;
  g.ry(kY1) = 1.0 - xi, g.ry(kY2) = xi;
  g.rz(kZ1) = 1.0 - xi, g.rz(kZ2) = xi;
  g.ry_x(kY1) = -1.0 / length, g.ry_x(kY2) = 1.0 / length;
  g.rz_x(kZ1) = -1.0 / length, g.rz_x(kZ2) = 1.0 / length;

  std::array<Component, 6> c;
  c[kXX].offset = c[kYY].offset = c[kZZ].offset = 0.5;
  // E_xx = (|r_x|^2 - 1)/2 + y k_z + z k_y + |y r_y,x + z r_z,x|^2 / 2.
  c[kXX].add(kYSquared, square(g.ry_x));
  c[kXX].add(kYZProduct, sym(g.ry_x, g.rz_x));
  c[kXX].add(kZSquared, square(g.rz_x));
  if (formulation == ElementFormulation::Continuum)
    add_continuum_strain(c, centreline_tangent(xi, length), g);
  else
    add_elastic_line_strain(c, xi, length, g);
  return c;
}

// The terms of one station at the element's state: 1/2 <G, C> and its
// gradient E G (a row over the 24 coordinates), and with velocities the rate
// <G, E^T Edot> and its gradient with respect to e, Edot G.
struct Evaluated {
  std::array<double, kMonomials> value{}, rate{};
  std::array<Row, kMonomials> gradient, gradient_rate;
};

// The nodal matrix with the element's first node moved to the origin.  Every
// shape vector that reaches a position block sums to zero over the two
// (r_x, r_xx are translation-invariant), so G_k0 + G_k4 = 0: the strains and
// their gradients are unchanged, and the Gram matrix holds products of
// element-sized vectors instead of absolute positions (on the 1423 m pipe
// |r|^2 / l^2 ~ 1e7 would cost seven digits of every strain).
NodalMatrix relative(const ElementVector& e) {
  NodalMatrix n = nodal_matrix(e);
  n.col(4) -= n.col(0);
  n.col(0).setZero();
  return n;
}

struct State {
  NodalMatrix nodal;
  Block gram;
  const NodalMatrix* nodal_rate = nullptr;
  Block gram_rate;
  bool jacobians = false;
};

// The terms of the monomial 1 (the centreline's) from their nonzeros; N's
// column 0 is zero (`relative`), so are the products of row 0.
void evaluate_constant(const Component& component, const State& s, Evaluated& out) {
  for (int t = 0; t < component.count; ++t) {
    if (component.monomial[t] != kOne) continue;
    double value = 0.0, rate = 0.0;
    if (s.jacobians) out.gradient[t].setZero();
    if (s.nodal_rate && s.jacobians) out.gradient_rate[t].setZero();
    for (const Component::Entry& entry : component.entries[t]) {
      if (entry.row == 0) continue;
      value += entry.value * s.gram(entry.row, entry.col);
      if (s.jacobians) out.gradient[t].segment<3>(3 * entry.col) += entry.value * s.nodal.col(entry.row);
      if (s.nodal_rate) {
        rate += entry.value * s.gram_rate(entry.row, entry.col);
        if (s.jacobians) out.gradient_rate[t].segment<3>(3 * entry.col) += entry.value * s.nodal_rate->col(entry.row);
      }
    }
    out.value[t] = 0.5 * value;
    out.rate[t] = rate;
  }
}

void evaluate(const Component& component, const State& s, Evaluated& out) {
  for (int t = 0; t < component.count; ++t) {
    const Block& g = component.g[t];
    out.value[t] = 0.5 * g.cwiseProduct(s.gram).sum();
    if (s.jacobians) {
      const NodalMatrix eg = s.nodal * g;
      out.gradient[t] = Eigen::Map<const Row>(eg.data());
    }
    if (s.nodal_rate) {
      out.rate[t] = g.cwiseProduct(s.gram_rate).sum();
      if (s.jacobians) {
        const NodalMatrix rg = *s.nodal_rate * g;
        out.gradient_rate[t] = Eigen::Map<const Row>(rg.data());
      }
    }
  }
}

template <int Rows>
using Vector = Eigen::Matrix<double, Rows, 1>;
template <int Rows>
using Square = Eigen::Matrix<double, Rows, Rows>;
template <int Rows>
using Operator = Eigen::Matrix<double, Rows, kElementCoordinates>;

// Strain, strain rate and their gradients of the selected components at a
// section point with monomials phi.
template <int Rows>
struct PointStrain {
  Vector<Rows> strain, rate;
  Operator<Rows> b, b_rate;  // dE/de, d(B edot)/de
};

template <int Rows>
void point_strain(const std::array<Component, 6>& c, const std::array<Evaluated, 6>& ev,
                  const std::array<int, Rows>& components, const Monomials& phi, const State& s, PointStrain<Rows>& p) {
  for (int row = 0; row < Rows; ++row) {
    const Component& comp = c[components[row]];
    const Evaluated& e = ev[components[row]];
    p.strain(row) = -comp.offset;
    p.rate(row) = 0.0;
    if (s.jacobians) p.b.row(row).setZero();
    if (s.nodal_rate && s.jacobians) p.b_rate.row(row).setZero();
    for (int t = 0; t < comp.count; ++t) {
      const double f = phi[comp.monomial[t]];
      if (f == 0.0) continue;
      p.strain(row) += f * e.value[t];
      if (s.jacobians) p.b.row(row) += f * e.gradient[t];
      if (s.nodal_rate) {
        p.rate(row) += f * e.rate[t];
        if (s.jacobians) p.b_rate.row(row) += f * e.gradient_rate[t];
      }
    }
  }
}

struct Accumulator {
  Block stress_weighted = Block::Zero();  // G_s = sum w S_i G_i
  ElementMatrix material = ElementMatrix::Zero();
  ElementMatrix damping = ElementMatrix::Zero();
  // Per station: sum over points of w S_i phi_m, the factor of G_i,m in G_s.
  std::array<std::array<double, kMonomials>, 6> coefficient{};

  void flush(const std::array<Component, 6>& c) {
    for (int i = 0; i < 6; ++i)
      for (int t = 0; t < c[i].count; ++t) {
        if (coefficient[i][t] != 0.0)
          for (const Component::Entry& entry : c[i].entries[t])
            stress_weighted(entry.row, entry.col) += coefficient[i][t] * entry.value;
        coefficient[i][t] = 0.0;
      }
  }
};

// Deposits the point's stress (weight included) into G_s, and its
// tangent, viscous matrix and rate terms into the Jacobians.
template <int Rows>
void deposit(const std::array<Component, 6>& c, const std::array<int, Rows>& components, const Monomials& phi,
             const PointStrain<Rows>& p, const Vector<Rows>& stress, const Square<Rows>* tangent,
             const Square<Rows>* viscous, const State& s, double weight, Accumulator& acc) {
  for (int row = 0; row < Rows; ++row) {
    const Component& comp = c[components[row]];
    for (int t = 0; t < comp.count; ++t)
      acc.coefficient[components[row]][t] += weight * stress(row) * phi[comp.monomial[t]];
  }
  if (!s.jacobians) return;
  if (tangent) acc.material.noalias() += p.b.transpose() * ((weight * *tangent) * p.b);
  if (viscous) {
    const Operator<Rows> weighted = (weight * *viscous) * p.b;
    acc.damping.noalias() += p.b.transpose() * weighted;
    acc.material.noalias() += weighted.transpose() * p.b_rate;
  }
}

constexpr std::array<int, 3> kBeamComponents = {kXX, kXZ, kXY};
constexpr std::array<int, 6> kAllComponents = {kXX, kYY, kZZ, kYZ, kXZ, kXY};

Vector6 embed_beam(const Vector<3>& beam) {
  Vector6 full = Vector6::Zero();
  for (int row = 0; row < 3; ++row) full(kBeamComponents[row]) = beam(row);
  return full;
}
Matrix6 embed_beam(const Square<3>& beam) {
  Matrix6 full = Matrix6::Zero();
  for (int r = 0; r < 3; ++r)
    for (int col = 0; col < 3; ++col) full(kBeamComponents[r], kBeamComponents[col]) = beam(r, col);
  return full;
}

// The centreline's Jacobian terms, stacked over the stations so that they
// become one matrix product at the end (small products one by one cost
// more in packing than in arithmetic): the rows of B and of the weighted
// tangent times B.
struct JacobianStack {
  static constexpr int kMaxStations = 10;
  static constexpr int kMaxRows = 6 * kMaxStations;
  Eigen::Matrix<double, kMaxRows, kElementCoordinates> b, tangent_b;
  int rows = 0;

  void add_to(ElementMatrix& material) const {
    material.noalias() += b.topRows(rows).transpose() * tangent_b.topRows(rows);
  }
};

using BeamTensor = ElementInternalForces::BeamTensor;
constexpr int kTensorBlocks = BeamTensor::kBlocks;
constexpr int kTensorSize = BeamTensor::kSize;
using InteriorNodal = Eigen::Matrix<double, 3, kTensorBlocks>;  // N without block 0
// sum_q T[(p,a),(q,b)] N_jq at (b' + 7 p' + 49 a', j).
using Contracted = Eigen::Matrix<double, kTensorSize * kTensorBlocks, 3>;

// U = T N^T (sum_q T[(p,a),(q,b)] N_jq) of the elastic tensor with N, and of
// the viscous one with N (when `nodal_rate` is not null) and with Ndot (when
// `viscous_rate` is not null too: only the Jacobian needs it).
void contract_right(const BeamTensor& tensor, const InteriorNodal& nodal, const InteriorNodal* nodal_rate,
                    Contracted& elastic, Contracted& viscous, Contracted* viscous_rate) {
  const Eigen::Matrix<double, 3, kTensorBlocks> n = nodal;
  for (int row = 0; row < BeamTensor::kRows; ++row) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero(), r = Eigen::Vector3d::Zero();
    for (int k = tensor.row_start[row]; k < tensor.row_start[row + 1]; ++k) {
      const int q = tensor.column[k];
      e += tensor.elastic[k] * n.col(q);
      if (nodal_rate) {
        v += tensor.viscous[k] * n.col(q);
        if (viscous_rate) r += tensor.viscous[k] * nodal_rate->col(q);
      }
    }
    elastic.row(row) = e.transpose();
    if (nodal_rate) viscous.row(row) = v.transpose();
    if (viscous_rate) viscous_rate->row(row) = r.transpose();
  }
}

// K[(i,a),(j,b)] += sum_p N_ip U[(b' + 7 p' + 49 a', j)] for blocks a, b >= 1:
// per (a', j), U's 49 rows from 49 a' are the 7 x 7 matrix Y(b', p').
void contract_left(const InteriorNodal& nodal, const Contracted& right, ElementMatrix& out) {
  using Slice = Eigen::Matrix<double, kTensorBlocks, kTensorBlocks>;
  const Eigen::Matrix<double, kTensorBlocks, 3> nodal_t = nodal.transpose();
  for (int j = 0; j < 3; ++j)
    for (int a = 0; a < kTensorBlocks; ++a) {
      const Eigen::Map<const Slice> y(right.data() + kTensorSize * a + right.rows() * j);
      const Eigen::Matrix<double, kTensorBlocks, 3> r = y.lazyProduct(nodal_t);  // (b', i)
      for (int b = 0; b < kTensorBlocks; ++b)
        for (int i = 0; i < 3; ++i) out(3 + 3 * a + i, 3 + 3 * b + j) += r(b, i);
    }
}

// sum_{j,b} U[(b' + 7 p' + 49 a', j)] V_jb: with U = T_v N^T and V = Ndot,
// T_v : sym(N^T Ndot) (T is symmetric in q, b).  Added to the stress
// matrix's interior.
void add_rate_stress(const Contracted& right, const InteriorNodal& other, Block& out) {
  for (int a = 0; a < kTensorBlocks; ++a)
    for (int p = 0; p < kTensorBlocks; ++p) {
      const int row = kTensorBlocks * (p + kTensorBlocks * a);
      double sum = 0.0;
      for (int j = 0; j < 3; ++j) sum += right.col(j).segment<kTensorBlocks>(row).dot(other.row(j).transpose());
      out(p + 1, a + 1) += sum;
    }
}

// T : D of the elastic tensor and an interior matrix D, added to the stress
// matrix's interior (row b' + 7 R of the layout, column q', times D(q', b')).
void add_elastic_stress(const BeamTensor& tensor, const Block& d, Block& out) {
  for (int r = 0; r < kTensorSize; ++r) {
    double sum = 0.0;
    for (int b = 0; b < kTensorBlocks; ++b) {
      const int row = b + kTensorBlocks * r;
      for (int k = tensor.row_start[row]; k < tensor.row_start[row + 1]; ++k)
        sum += tensor.elastic[k] * d(tensor.column[k] + 1, b + 1);
    }
    out(r % kTensorBlocks + 1, r / kTensorBlocks + 1) += sum;
  }
}

// Block 0 (the first node's position) from block 4: G[., 0] = -G[., 4].
void fill_first_position(ElementMatrix& k) {
  k.middleCols<3>(0) = -k.middleCols<3>(12);
  k.middleRows<3>(0) = -k.middleRows<3>(12);
}
void fill_first_position(Block& g) {
  g.col(0) = -g.col(4);
  g.row(0) = -g.row(4);
}

// The 7 x 7 interior (blocks 1..7) of an 8 x 8 matrix, as a 49-vector p' + 7 a'.
Eigen::Matrix<double, kTensorSize, 1> interior(const Block& g) {
  Eigen::Matrix<double, kTensorSize, 1> v;
  for (int a = 0; a < kTensorBlocks; ++a)
    for (int p = 0; p < kTensorBlocks; ++p) v(p + kTensorBlocks * a) = g(p + 1, a + 1);
  return v;
}

// The tensors' part of the element: the stress matrix into `acc` and, with
// Jacobians, the stiffness and damping (docs/element.md).
void add_tensor_part(const BeamTensor& tensor, const State& s, bool viscous_on, Accumulator& acc) {
  const InteriorNodal nodal = s.nodal.rightCols<kTensorBlocks>();
  InteriorNodal nodal_rate;
  if (viscous_on) nodal_rate = s.nodal_rate->rightCols<kTensorBlocks>();
  // Per thread: 3 x 8 KB.
  thread_local Contracted elastic, viscous, viscous_rate;
  contract_right(tensor, nodal, viscous_on ? &nodal_rate : nullptr, elastic, viscous,
                 viscous_on && s.jacobians ? &viscous_rate : nullptr);
  Block stress = Block::Zero();
  add_elastic_stress(tensor, 0.5 * (s.gram - tensor.reference_gram), stress);
  if (viscous_on) add_rate_stress(viscous, nodal_rate, stress);
  fill_first_position(stress);
  acc.stress_weighted += stress;
  if (!s.jacobians) return;
  // Blocks 1..7 only: add() fills block 0 of the whole element's matrices.
  if (viscous_on) {
    contract_left(nodal, viscous, acc.damping);
    elastic += viscous_rate;
  }
  contract_left(nodal, elastic, acc.material);
}

// The centreline's elastic stress into `acc` and its Jacobian rows into
// `stack` (deposit<6> with the product left to JacobianStack::add_to).
void deposit_centre(const std::array<Component, 6>& c, const PointStrain<6>& p, const Vector6& stress,
                    const Matrix6* tangent, const State& s, double weight, Accumulator& acc, JacobianStack& stack) {
  for (int row = 0; row < 6; ++row) {
    const Component& comp = c[kAllComponents[row]];
    for (int t = 0; t < comp.count; ++t)
      if (comp.monomial[t] == kOne) acc.coefficient[kAllComponents[row]][t] += weight * stress(row);
  }
  if (!s.jacobians) return;
  stack.b.middleRows<6>(stack.rows) = p.b;
  stack.tangent_b.middleRows<6>(stack.rows).noalias() = (weight * *tangent) * p.b;
  stack.rows += 6;
}

double beam_energy_closed_form(const ElementInternalForces::Station& station, const std::array<Evaluated, 6>& evaluated,
                               const Vector<3>& modulus) {
  double energy = 0.0;
  for (int r = 0; r < 3; ++r) {
    const Component& comp = station.component[kBeamComponents[r]];
    const Evaluated& ev = evaluated[kBeamComponents[r]];
    Eigen::Matrix<double, kMonomials, 1> a = Eigen::Matrix<double, kMonomials, 1>::Zero();
    for (int u = 0; u < comp.count; ++u) a(u) = ev.value[u] - (comp.monomial[u] == kOne ? comp.offset : 0.0);
    energy += 0.5 * modulus(r) * a.dot(station.beam[r].moment * a);
  }
  return energy;
}

}  // namespace

ViscousLaw make_viscous_law(const SmallStrainModuli& moduli, double gamma_d, double gamma_s, double gamma_b) {
  ViscousLaw law;
  // S_visc = 2 mu gamma_d dev(Edot) + K gamma_s tr(Edot) I
  law.full = isotropic_voigt_matrix(moduli.bulk * gamma_s - 2.0 / 3.0 * moduli.shear * gamma_d, moduli.shear * gamma_d);
  law.beam_normal = moduli.youngs * gamma_b;
  law.beam_shear = moduli.shear * gamma_d;
  return law;
}

ElementInternalForces::ElementInternalForces(double length, const AnnulusSection& section, const MaterialLaw& material,
                                             const ViscousLaw& viscous, const ElementQuadratureOptions& options)
    : length_(length),
      material_(material),
      viscous_(viscous),
      locking_cure_(options.locking_cure),
      closed_form_section_(options.closed_form_section),
      beam_normal_modulus_(material.moduli().youngs),
      beam_shear_modulus_(material.moduli().shear),
      area_(section.area()) {
  for (const auto& p : section.points()) section_points_.push_back({monomials(p.y, p.z), p.weight});
  if (options.axial_points > JacobianStack::kMaxStations)
    throw std::logic_error("internal forces: more than 10 axial points");
  for (const auto& axial : gauss_legendre(options.axial_points, 0.0, 1.0)) {
    Station station{axial.weight * length, station_strain(options.formulation, axial.x, length), {}};
    for (Component& comp : station.component) comp.index_entries();
    for (int r = 0; r < 3; ++r) {
      const Component& comp = station.component[kBeamComponents[r]];
      BeamMoments& beam = station.beam[r];
      bool has_constant = false;
      for (int t = 0; t < comp.count; ++t) has_constant |= comp.monomial[t] == kOne;
      if (comp.offset != 0.0 && !has_constant)
        throw std::logic_error("internal forces: a strain offset without a constant term");
      for (const SectionPoint& q : section_points_)
        for (int t = 0; t < comp.count; ++t)
          for (int u = 0; u < comp.count; ++u)
            beam.moment(t, u) += station.weight * q.weight * q.phi[comp.monomial[t]] * q.phi[comp.monomial[u]];
      // The odd moments (of y, z, y z, y^3, ...) vanish on the annulus' symmetric
      // points; their sums leave rounding (1e-17 relative), which would fill
      // the beam tensor's structural zeros.
      for (int t = 0; t < comp.count; ++t)
        for (int u = 0; u < comp.count; ++u)
          if (t != u && std::abs(beam.moment(t, u)) <= 1e-13 * std::sqrt(beam.moment(t, t) * beam.moment(u, u)))
            beam.moment(t, u) = 0.0;
    }
    stations_.push_back(std::move(station));
  }
  if (locking_cure_ && closed_form_section_) build_beam_tensor(viscous);
}

// T_r = sum_stations sum_tu M_tu G_t (x) G_u per beam law entry r (normal:
// xx; shear: xz, xy), as (G M G^T) of the terms' interiors, and the
// centreline's viscous tensor sum_stations w A sum_ij V_ij G_i (x) G_j of its
// constant terms (docs/element.md).
void ElementInternalForces::build_beam_tensor(const ViscousLaw& viscous) {
  using Square49 = Eigen::Matrix<double, kTensorSize, kTensorSize>;
  beam_tensor_ = std::make_unique<BeamTensor>();
  Square49 normal = Square49::Zero(), shear = Square49::Zero(), centre = Square49::Zero();
  const Matrix6 centre_viscous =
      viscous.full -
      embed_beam(Square<3>(Eigen::Vector3d(viscous.beam_normal, viscous.beam_shear, viscous.beam_shear).asDiagonal()));
  for (const Station& station : stations_) {
    for (const Component& comp : station.component)
      for (int t = 0; t < comp.count; ++t)
        if (comp.g[t].col(0) != -comp.g[t].col(4) || comp.g[t].row(0) != -comp.g[t].row(4))
          throw std::logic_error("internal forces: a strain term that is not translation-invariant");
    for (int r = 0; r < 3; ++r) {
      const Component& comp = station.component[kBeamComponents[r]];
      const int n = comp.count;
      const Eigen::MatrixXd moment = station.beam[r].moment.topLeftCorner(n, n);
      Eigen::Matrix<double, kTensorSize, Eigen::Dynamic> terms(kTensorSize, n);
      for (int t = 0; t < n; ++t) terms.col(t) = interior(comp.g[t]);
      (r == 0 ? normal : shear).noalias() += terms * moment * terms.transpose();
    }
    Eigen::Matrix<double, kTensorSize, 6> constant = Eigen::Matrix<double, kTensorSize, 6>::Zero();
    for (int row = 0; row < 6; ++row) {
      const Component& comp = station.component[kAllComponents[row]];
      for (int t = 0; t < comp.count; ++t)
        if (comp.monomial[t] == kOne) constant.col(row) = interior(comp.g[t]);
    }
    centre.noalias() += (station.weight * area_) * constant * centre_viscous * constant.transpose();
  }
  const Square49 elastic = beam_normal_modulus_ * normal + beam_shear_modulus_ * shear;
  const Square49 viscous_tensor = viscous.beam_normal * normal + viscous.beam_shear * shear + centre;
  // Row b' + 7 R, column q' of the layout is T(R, q' + 7 b'), symmetrized.
  auto at = [](const Square49& t, int row, int q) {
    const int r = row / kTensorBlocks, b = row % kTensorBlocks;
    return 0.5 * (t(r, q + kTensorBlocks * b) + t(q + kTensorBlocks * b, r));
  };
  BeamTensor& tensor = *beam_tensor_;
  NodalMatrix reference = NodalMatrix::Zero();  // r1 at the origin, along x
  reference.col(1) = reference.col(5) = Eigen::Vector3d::UnitX();
  reference.col(2) = reference.col(6) = Eigen::Vector3d::UnitY();
  reference.col(3) = reference.col(7) = Eigen::Vector3d::UnitZ();
  reference.col(4) = length_ * Eigen::Vector3d::UnitX();
  tensor.reference_gram = reference.transpose() * reference;
  for (int row = 0; row < BeamTensor::kRows; ++row) {
    tensor.row_start[row] = static_cast<int>(tensor.column.size());
    for (int q = 0; q < kTensorBlocks; ++q) {
      const double e = at(elastic, row, q), v = at(viscous_tensor, row, q);
      if (e == 0.0 && v == 0.0) continue;
      tensor.column.push_back(q);
      tensor.elastic.push_back(e);
      tensor.viscous.push_back(v);
    }
  }
  tensor.row_start[BeamTensor::kRows] = static_cast<int>(tensor.column.size());
}

ElementInternalForces::~ElementInternalForces() = default;

// Long by design: one pass over the stations, the section treatments (closed
// form, point by point, no cure) side by side on one shared accumulator.
void ElementInternalForces::add(const ElementVector& e, const ElementVector* edot, ElementVector& force,
                                ElementMatrix* stiffness, ElementMatrix* damping) const {
  State s;
  s.nodal = relative(e);
  s.gram.noalias() = s.nodal.transpose() * s.nodal;
  s.jacobians = stiffness || damping;
  NodalMatrix nodal_rate;
  if (edot && viscous_.active()) {
    nodal_rate = relative(*edot);
    s.nodal_rate = &nodal_rate;
    s.gram_rate.noalias() = s.nodal.transpose() * nodal_rate;
  }
  const bool viscous_on = s.nodal_rate != nullptr;
  Accumulator acc;

  const Square<3> beam_elastic =
      Eigen::Vector3d(beam_normal_modulus_, beam_shear_modulus_, beam_shear_modulus_).asDiagonal();
  const Square<3> beam_viscous =
      Eigen::Vector3d(viscous_.beam_normal, viscous_.beam_shear, viscous_.beam_shear).asDiagonal();
  const Matrix6 centre_viscous = viscous_.full - embed_beam(beam_viscous);
  const Monomials centreline = monomials(0.0, 0.0);

  // The mean state with the full law, less its beam part (which the section
  // sums hold).
  const auto centre_law = [&](const Vector6& strain, Vector6& stress, Matrix6* tangent) {
    material_.stress(strain, stress, tangent);
    const Vector<3> beam_strain(strain(kXX), strain(kXZ), strain(kXY));
    stress -= embed_beam(Vector<3>(beam_elastic * beam_strain));
    if (tangent) *tangent -= embed_beam(beam_elastic);
  };
  std::array<Evaluated, 6> evaluated;
  if (beam_tensor_) {
    // The beam part and every viscous term are the tensors'; per station
    // remains the centreline's law (less its beam part), from the strain
    // terms' constants.
    add_tensor_part(*beam_tensor_, s, viscous_on, acc);
    State centre = s;
    centre.nodal_rate = nullptr;
    // Per thread: about 23 KB, too much for every call's stack frame.
    thread_local JacobianStack stack;
    stack.rows = 0;
    for (const Station& station : stations_) {
      for (int i = 0; i < 6; ++i) evaluate_constant(station.component[i], centre, evaluated[i]);
      PointStrain<6> c;
      point_strain<6>(station.component, evaluated, kAllComponents, centreline, centre, c);
      Vector6 stress;
      Matrix6 tangent;
      centre_law(c.strain, stress, s.jacobians ? &tangent : nullptr);
      deposit_centre(station.component, c, stress, s.jacobians ? &tangent : nullptr, centre, station.weight * area_,
                     acc, stack);
      acc.flush(station.component);
    }
    if (s.jacobians) {
      stack.add_to(acc.material);
      // Every part is translation-invariant: block 0 is minus block 4.
      fill_first_position(acc.material);
      fill_first_position(acc.damping);
    }
  } else {
    for (const Station& station : stations_) {
      for (int i = 0; i < 6; ++i) evaluate(station.component[i], s, evaluated[i]);
      if (locking_cure_) {
        // The variation across the section with the Poisson-free beam law.
        PointStrain<3> p;
        for (const SectionPoint& q : section_points_) {
          point_strain<3>(station.component, evaluated, kBeamComponents, q.phi, s, p);
          Vector<3> stress = beam_elastic * p.strain;
          if (viscous_on) stress.noalias() += beam_viscous * p.rate;
          deposit<3>(station.component, kBeamComponents, q.phi, p, stress, &beam_elastic,
                     viscous_on ? &beam_viscous : nullptr, s, station.weight * q.weight, acc);
        }
        // The mean state with the full law, less its beam part.
        PointStrain<6> c;
        point_strain<6>(station.component, evaluated, kAllComponents, centreline, s, c);
        Vector6 stress;
        Matrix6 tangent;
        centre_law(c.strain, stress, s.jacobians ? &tangent : nullptr);
        if (viscous_on) stress.noalias() += centre_viscous * c.rate;
        deposit<6>(station.component, kAllComponents, centreline, c, stress, s.jacobians ? &tangent : nullptr,
                   viscous_on ? &centre_viscous : nullptr, s, station.weight * area_, acc);
      } else {
        PointStrain<6> p;
        for (const SectionPoint& q : section_points_) {
          point_strain<6>(station.component, evaluated, kAllComponents, q.phi, s, p);
          Vector6 stress;
          Matrix6 tangent;
          material_.stress(p.strain, stress, s.jacobians ? &tangent : nullptr);
          if (viscous_on) stress.noalias() += viscous_.full * p.rate;
          deposit<6>(station.component, kAllComponents, q.phi, p, stress, s.jacobians ? &tangent : nullptr,
                     viscous_on ? &viscous_.full : nullptr, s, station.weight * q.weight, acc);
        }
      }
      acc.flush(station.component);
    }
  }

  const NodalMatrix nodal_force = s.nodal * acc.stress_weighted;
  force += Eigen::Map<const ElementVector>(nodal_force.data());
  if (stiffness) {
    *stiffness += acc.material;
    // + G_s (x) I_3, the geometric stiffness.
    for (int l = 0; l < kElementBlocks; ++l)
      for (int k = 0; k < kElementBlocks; ++k)
        stiffness->block<3, 3>(3 * k, 3 * l).diagonal().array() += acc.stress_weighted(k, l);
  }
  if (damping) *damping += acc.damping;
}

double ElementInternalForces::strain_energy(const ElementVector& e) const {
  State s;
  s.nodal = relative(e);
  s.gram.noalias() = s.nodal.transpose() * s.nodal;
  const Monomials centreline = monomials(0.0, 0.0);
  auto beam_energy = [&](const Vector<3>& strain) {
    return 0.5 * (beam_normal_modulus_ * strain(0) * strain(0) +
                  beam_shear_modulus_ * (strain(1) * strain(1) + strain(2) * strain(2)));
  };
  double energy = 0.0;
  std::array<Evaluated, 6> evaluated;
  for (const Station& station : stations_) {
    for (int i = 0; i < 6; ++i) evaluate(station.component[i], s, evaluated[i]);
    if (locking_cure_) {
      if (closed_form_section_) {
        energy += beam_energy_closed_form(station, evaluated,
                                          Vector<3>(beam_normal_modulus_, beam_shear_modulus_, beam_shear_modulus_));
      } else {
        PointStrain<3> p;
        for (const SectionPoint& q : section_points_) {
          point_strain<3>(station.component, evaluated, kBeamComponents, q.phi, s, p);
          energy += station.weight * q.weight * beam_energy(p.strain);
        }
      }
      PointStrain<6> c;
      point_strain<6>(station.component, evaluated, kAllComponents, centreline, s, c);
      const Vector<3> beam_strain(c.strain(kXX), c.strain(kXZ), c.strain(kXY));
      energy += station.weight * area_ * (material_.energy(c.strain) - beam_energy(beam_strain));
    } else {
      PointStrain<6> p;
      for (const SectionPoint& q : section_points_) {
        point_strain<6>(station.component, evaluated, kAllComponents, q.phi, s, p);
        energy += station.weight * q.weight * material_.energy(p.strain);
      }
    }
  }
  return energy;
}

}  // namespace ancfit
