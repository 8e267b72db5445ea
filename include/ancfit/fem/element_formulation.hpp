#pragma once

namespace ancfit {

// The element's strain interpolation (docs/element.md).  ElasticLine: the
// bending curvature from the centreline's second derivative r_xx against the
// nodal section gradients, transverse and shear strains tied at the nodes
// (converges like a cubic Hermite beam, no curvature-thickness locking).
// Continuum: the thesis' fully parameterized element, strains from
// D = [r_x r_y r_z] everywhere (curvature constant per element, h^2).
enum class ElementFormulation { ElasticLine, Continuum };

}  // namespace ancfit
