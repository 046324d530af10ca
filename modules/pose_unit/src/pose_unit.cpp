#include "rtgs/modules/pose_unit.hpp"

namespace rtgs::modules {

PoseUnit::PoseUnit(sc_core::sc_module_name name)
    : sc_module(name), bus(std::string(this->name()), platform::kInitRtgs, 200), sig_updates("updates"),
      sig_converged("converged") {}

}  // namespace rtgs::modules
