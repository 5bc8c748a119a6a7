find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core module.cpp register_errors.cpp register_world.cpp register_controller.cpp register_python_controller.cpp register_terms.cpp)
target_link_libraries(_core PRIVATE swarmnav_core)
target_include_directories(_core BEFORE PRIVATE ${SWARMNAV_BOX2D_FENCE})  # Box2D: spatial room only
install(TARGETS _core LIBRARY DESTINATION swarmnav)
