// The index matrices of the global methods by the names sensitivity.json and
// the CSV tables give them, in the order of the CSV columns; private to
// src/sensitivity/.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ancfit/sensitivity/morris.hpp"
#include "ancfit/sensitivity/sobol.hpp"

namespace ancfit {

using NamedMatrices = std::vector<std::pair<std::string, const Eigen::MatrixXd*>>;

inline NamedMatrices index_matrices(const MorrisResult& i) {
  return {{"mu", &i.mu}, {"mu_star", &i.mu_star}, {"sigma", &i.sigma}, {"mu_star_conf", &i.mu_star_conf}};
}

inline NamedMatrices index_matrices(const SobolResult& i) {
  return {{"S1", &i.S1}, {"S1_conf", &i.S1_conf}, {"ST", &i.ST}, {"ST_conf", &i.ST_conf}};
}

}  // namespace ancfit
