// The constitutive laws the element knows, by name only: the case names one
// (case.hpp, MaterialSpec), the factories of material.hpp build it from its
// constants.  Kept apart so that the case can name a law without Eigen.
#pragma once

namespace ancfit {

enum class MaterialModel { Hookean, NeoHookean, MooneyRivlin };

// The law's name as case files spell it ("hookean", "neo-hookean",
// "mooney-rivlin"); the schema declares the same spelling and a test
// (test_case_schema.cpp) keeps the two equal.
const char* law_name(MaterialModel model);

}  // namespace ancfit
