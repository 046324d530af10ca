#include "rtgs/modules/stage_buffer.hpp"

namespace rtgs::modules {

StageBuffer::StageBuffer(sc_core::sc_module_name name, uint64_t capacity_entries)
    : sc_module(name), bus(std::string(this->name()), platform::kInitRtgs), sig_occupancy("occupancy"),
      capacity_(capacity_entries) {}

}  // namespace rtgs::modules
