#pragma once
// Every controller kind's registry entry, one file each; registry.cpp lists them once.
#include "swarmnav/control/registry.hpp"

namespace swarmnav {

ControllerKind paperKind();           // paper_controller.cpp
ControllerKind orcaKind();            // orca_controller.cpp
ControllerKind socialForceKind();     // social_force_controller.cpp
ControllerKind bug2Kind();            // bug_controller.cpp
ControllerKind potentialFieldKind();  // potential_field_controller.cpp
ControllerKind targetOnlyKind();      // target_controller.cpp

}  // namespace swarmnav
