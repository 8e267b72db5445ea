// make_hydro_force: the hydrodynamic model named by the case (model.md §6).
#include "ancfit/model/hydrodynamics.hpp"

#include <memory>
#include <stdexcept>
#include <utility>

#include "ancfit/data/force_table_reader.hpp"
#include "ancfit/model/force_table.hpp"

namespace ancfit {

std::unique_ptr<HydroForce> make_hydro_force(const Case& c, std::shared_ptr<const ForceTable> table) {
  switch (c.hydro.model) {
    case HydroModel::None:
      return nullptr;
    case HydroModel::Crossflow:
      return make_crossflow_force(c);
    case HydroModel::Table:
      if (!table) throw std::invalid_argument("make_hydro_force: hydro.model = \"table\" without the table read");
      return make_table_force(c, std::move(table));
  }
  return nullptr;
}

std::unique_ptr<HydroForce> make_hydro_force(const Case& c) { return make_hydro_force(c, read_case_force_table(c)); }

}  // namespace ancfit
