// make_hydro_force: the hydrodynamic model named by the case (model.md §6).
#include "ancfit/model/hydrodynamics.hpp"

#include <memory>

#include "ancfit/general/errors.hpp"
#include "ancfit/model/force_table.hpp"

namespace ancfit {

std::unique_ptr<HydroForce> make_hydro_force(const Case& c) {
  switch (c.hydro.model) {
    case HydroModel::None:
      return nullptr;
    case HydroModel::Crossflow:
      return make_crossflow_force(c);
    case HydroModel::Table:
      if (c.hydro.table.empty())
        throw InputError((c.source.empty() ? std::string("case") : c.source.string()) +
                         ": hydro.table: expected a force table file for model \"table\", got "
                         "nothing");
      return make_table_force(c,
                              std::make_shared<const ForceTable>(read_force_table(c.hydro.table)));
  }
  return nullptr;
}

}  // namespace ancfit
