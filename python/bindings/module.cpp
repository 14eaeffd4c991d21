/// \file module.cpp
/// The extension module hmpc._hmpc (imported by the `hmpc` package).
#include "bindings.hpp"
#include "hmpc/sim/plant.hpp"

NB_MODULE(_hmpc, m) {
  m.doc() =
      "hmpc: hierarchical MPC for modular robot arms (the C++ library's Python API). "
      "Arrays are float64 numpy arrays; sizes, units and frames as in the C++ headers.";
  hmpc::python::bind_model(m);
  hmpc::python::bind_summary(m);
  hmpc::python::bind_control(m);
  m.attr("mujoco_version") = hmpc::MujocoPlant::mujoco_version();
}
